// plotly.min.js (4.8 MB) is loaded when a plot is first wanted, not with the page: executing it
// takes the page's main thread for 0.3-5 s (this machine, idle to loaded), which held back the
// first zero map while the page waited for it (a deferred script runs before the page's module).
// loadPlotly() adds the script once; every caller gets the same promise.

let loading = null;

export function loadPlotly() {
  if (window.Plotly) return Promise.resolve(window.Plotly);
  if (!loading) {
    loading = new Promise((resolve, reject) => {
      const script = document.createElement("script");
      script.src = "/vendor/plotly.min.js";
      script.onload = () => resolve(window.Plotly);
      script.onerror = () => {
        loading = null; // a later call tries again
        script.remove();
        reject(new Error("plotly.min.js could not be loaded from /vendor/plotly.min.js"));
      };
      document.head.append(script);
    });
  }
  return loading;
}

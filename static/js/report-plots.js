// The saved report's plots, drawn by the page's own builders (plots.js): each F_i against F̂_i
// at the report's ε with its kinds (dashed where dropped) and |F − F̂|, and the shares against
// speed. The data is the report's #report-data block (app/reports/render.py: the significance
// report as saved, the vocabulary's term kinds, the arm's joint types). The report inlines this
// module after format.js and plots.js, without their import lines (render.py, plot_script).

import { PLOT_CONFIG, forcePlot, speedPlots } from "./plots.js";
import { errorPlot, modelName, tradeoffPlot } from "./control-plots.js";

function drawReportPlots() {
  const block = document.getElementById("report-data");
  if (!block || typeof window.Plotly === "undefined") return;
  const data = JSON.parse(block.textContent);
  const report = data.significance;
  for (const force of report?.forces || []) {
    const div = document.getElementById(`plot-F${force.joint}`);
    if (!div) continue;
    const { traces, layout } = forcePlot(report, force, data.kinds, data.joint_types, report.threshold ?? 0);
    window.Plotly.newPlot(div, traces, layout, PLOT_CONFIG);
  }
  if (data.speeds) {
    const plots = speedPlots(data.speeds, data.kinds);
    window.Plotly.newPlot("plot-speeds", plots.shares.traces, plots.shares.layout, PLOT_CONFIG);
    window.Plotly.newPlot("plot-speed-ratios", plots.ratios.traces, plots.ratios.layout, PLOT_CONFIG);
  }
  const control = data.control;
  if (control) { // the Control tab's sweep (app/reports/control.py)
    const tradeoff = tradeoffPlot(control.rows, control.chosen);
    window.Plotly.newPlot("plot-control-tradeoff", tradeoff.traces, tradeoff.layout, PLOT_CONFIG);
    if (document.getElementById("plot-control-error")) {
      const error = errorPlot(control.t, control.error, { jointTypes: data.joint_types, name: modelName(control.rows[control.chosen]) });
      window.Plotly.newPlot("plot-control-error", error.traces, error.layout, PLOT_CONFIG);
    }
  }
}

drawReportPlots();

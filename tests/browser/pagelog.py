"""Scripts the browser tests run in the page (shared by the test modules of this folder)."""

LOG_REQUESTS = """() => {
    window.requests = [];  // "fetch <path>" and "abort <path>", in order
    const fetch0 = window.fetch;
    window.fetch = (url, options = {}) => {
        window.requests.push(`fetch ${url}`);
        options.signal?.addEventListener('abort', () => window.requests.push(`abort ${url}`));
        return fetch0(url, options);
    };
}"""
"""Log every fetch and its abort in ``window.requests`` ("fetch <path>", "abort <path>")."""


def hold_first_request(page, pattern: str) -> list:
    """Keep the first request matching ``pattern`` in flight (never answered unless the test
    continues it) and let later ones through; the list holds the held route."""
    held: list = []

    def route(request_route) -> None:
        if held:
            request_route.continue_()
        else:
            held.append(request_route)

    page.route(pattern, route)
    return held

"""One router per resource; ``ROUTERS`` is the table create_app() includes."""

from __future__ import annotations

from app.web.routes import (
    analysis,
    arms,
    control,
    derivations,
    functions,
    identification,
    notes,
    pages,
    reports,
    vocabulary,
    worked,
)

ROUTERS = [analysis.router, arms.router, vocabulary.router, derivations.router, functions.router,
           reports.router, notes.router, pages.router, identification.router, control.router,
           worked.router]

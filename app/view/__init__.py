"""The 3D view (viser). ``install(app, settings)`` adds its routes and lifecycle to the app.

Placeholder until the view lands: it adds nothing yet.
"""

from __future__ import annotations

from typing import Any


def install(app: Any, settings: Any) -> None:
    """Register the view's routes and start/stop hooks on the FastAPI ``app``."""
    return None

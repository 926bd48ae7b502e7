"""Ids of view sessions and derivation/codegen jobs: ``<node>.<token>`` when the process has
a node name (``TERMSCOPE_NODE``), else the token alone.

The token is :func:`secrets.token_urlsafe` (12 bytes: 16 characters of ``[A-Za-z0-9_-]``),
which never holds a ``.``, so a reverse proxy can route a request by its id's node prefix
(``^<node>\\.``) to the process that holds it (docs/deployment.md, section 3).
"""

from __future__ import annotations

import re
import secrets

NODE = re.compile(r"[a-z0-9]{1,16}")
"""A node name: 1–16 lowercase letters or digits (TERMSCOPE_NODE)."""


def new_id(node: str = "") -> str:
    """A fresh unguessable id, prefixed ``<node>.`` when ``node`` is given."""
    token = secrets.token_urlsafe(12)
    return f"{node}.{token}" if node else token


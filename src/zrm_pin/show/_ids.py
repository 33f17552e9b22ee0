"""Scene ids that depend on what is drawn only: meshcat's ``uuid1`` ids replaced by ids from path and content.

meshcat gives every geometry, material, texture, image and object it lowers a ``uuid.uuid1()``: the
host's network (MAC) address and the time. Those ids travel to the server in every ``set_object``
command and end up in every static page, so two pages of the same motion differed, and each page
told which machine made it and when. :func:`stable_ids` rewrites one lowered command before it is
sent: each id becomes a name-based ``uuid5`` of the command's content (its path included, with the
ids themselves left out) and of the id's rank in it, so the same drawing at the same path gets the
same ids on every run and every machine, and two drawings (another path or another content) get
other ids. meshcat itself is not patched: the client window of :mod:`zrm_pin.show.server` calls
this on what it sends.
"""

from __future__ import annotations

import hashlib
import uuid
from collections.abc import Mapping
from typing import Any

import umsgpack

__all__ = ["NAMESPACE", "stable_ids"]

#: The namespace of the ids (a ``uuid5`` of the project's name in the URL namespace).
NAMESPACE = uuid.uuid5(uuid.NAMESPACE_URL, "zrm_pin/show/scene-ids")


def _collect(node: object, found: dict[str, None]) -> None:
    """Add every value of a ``uuid`` key under ``node`` to ``found``, in the order they first appear."""
    if isinstance(node, Mapping):
        for key, value in node.items():
            if key == "uuid" and isinstance(value, str):
                found.setdefault(value, None)
            else:
                _collect(value, found)
    elif isinstance(node, (list, tuple)):
        for item in node:
            _collect(item, found)


def _replace(node: Any, ids: Mapping[str, str]) -> Any:
    """Return a copy of ``node`` in which every string that is a key of ``ids`` is replaced by its value."""
    if isinstance(node, str):
        return ids.get(node, node)
    if isinstance(node, Mapping):
        return {key: _replace(value, ids) for key, value in node.items()}
    if isinstance(node, (list, tuple)):
        return [_replace(item, ids) for item in node]
    return node


def stable_ids(command: dict[str, Any]) -> dict[str, Any]:
    """Return a lowered meshcat command with its ids derived from its path and content, not from host and time.

    Every id (the value of a ``uuid`` key, and each reference to it: an object's ``geometry`` and
    ``material``, a material's ``map``, a texture's ``image``) is replaced by the same new id. The
    new id of rank ``k`` is ``uuid5(NAMESPACE, "<sha256 of the command with its ids blanked>/<k>")``.

    Args:
        command: What ``command.lower()`` returned (``set_object`` carries ids; others pass through).

    Returns:
        The command to send: a new one if it held ids, else ``command`` itself.
    """
    found: dict[str, None] = {}
    _collect(command, found)
    if not found:
        return command
    blank = _replace(command, dict.fromkeys(found, ""))
    digest = hashlib.sha256(umsgpack.packb(blank)).hexdigest()
    ids = {old: str(uuid.uuid5(NAMESPACE, f"{digest}/{rank}")) for rank, old in enumerate(found)}
    replaced: dict[str, Any] = _replace(command, ids)
    return replaced

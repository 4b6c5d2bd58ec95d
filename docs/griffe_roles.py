"""Griffe extension for the API pages: the docstrings' Sphinx roles as mkdocstrings cross-references.

The docstrings are numpy style and keep Sphinx roles (``:func:`solve```, ``:data:`~rigidspin.batch.DEFAULT_BLOCK```),
which read well in ``help()`` and in an editor but which mkdocstrings prints as they stand. Once the whole package
is loaded, each role becomes an autorefs link ``[`name`][full.path]`` where its target is an object of the package
(resolved as Sphinx does: as written, then inside the current module, then inside the current class), and plain
inline code where it is not (an outside name such as ``numpy.ndarray``): no raw role and no broken link reaches a
page. ``~`` shows the last component only, as in Sphinx.
"""

from __future__ import annotations

import re
from typing import Any

import griffe

_ROLE = re.compile(r":(?:py:)?(func|meth|class|data|attr|mod|obj|exc|const):`(~?)([^`<>]+?)`")


def _lookup(collection, path: str):
    try:
        return collection.get_member(path)
    except (KeyError, ValueError, AttributeError):
        return None


def _target(obj, name: str) -> str | None:
    """The full path a role's name refers to, or None if it is not an object of the loaded package."""
    collection = obj.modules_collection
    scopes = [name]
    module = obj if obj.is_module else obj.module
    scopes.append(f"{module.path}.{name}")
    parent = obj if obj.is_class else (obj.parent if obj.parent is not None and obj.parent.is_class else None)
    if parent is not None:
        scopes.append(f"{parent.path}.{name}")
    for path in scopes:
        member = _lookup(collection, path)
        if member is not None:
            return path if _rendered(member, path) else None
    return None


def _rendered(member, path: str) -> bool:
    """Whether the API pages show ``member`` (so that a link to it has an anchor): no private component (the
    pages filter them out), and no attribute without a docstring (griffe reads none from ``#:`` comments)."""
    if any(part.startswith("_") for part in path.split(".")):
        return False
    target = member.final_target if member.is_alias else member
    return not (target.is_attribute and target.docstring is None)


def rewrite(text: str, obj) -> str:
    """``text`` with every Sphinx role replaced (see the module docstring)."""

    def sub(m: re.Match) -> str:
        kind, short, name = m.group(1), m.group(2) == "~", m.group(3).strip()
        shown = name.rsplit(".", 1)[-1] if short else name
        if kind in ("func", "meth"):
            shown += "()"
        target = _target(obj, name)
        return f"[`{shown}`][{target}]" if target else f"`{shown}`"

    return _ROLE.sub(sub, text)


class SphinxRoles(griffe.Extension):
    """Rewrite the roles of every docstring of a package once it is loaded (targets need the whole package)."""

    def on_package(self, *, pkg: griffe.Module, **kwargs: Any) -> None:
        stack = [pkg]
        while stack:
            obj = stack.pop()
            if obj.is_alias:
                continue
            if obj.docstring is not None:
                obj.docstring.value = rewrite(obj.docstring.value, obj)
            stack.extend(m for m in obj.members.values() if not m.is_alias)

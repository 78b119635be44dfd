"""Named plug-ins: planners, search strategies, dispatch and traffic policies, plume models and
study kinds are each one `Registry`, so every plug-in point is looked up, reported and extended
the same way.

A name comes from YAML, the command line or Python; Python may also pass the object itself
(`resolve`). An unknown name is a one-line `ConfigError` (`UnknownName`) with the closest known
name. A module that registers its plug-ins may be reloaded (while developing one): the reloaded
object has the same module and qualified name as the one it replaces, so it takes its place
instead of being refused as a second plug-in under a taken name.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Iterator
from typing import Any, Generic, TypeVar, overload

from factory_sim.config.yamlsafe import ConfigError

T = TypeVar("T")
P = TypeVar("P")


class UnknownName(ConfigError):
    """A name no plug-in has. It comes from no file, so its line is the problem alone."""

    def __init__(self, message: str) -> None:
        ValueError.__init__(self, message)
        self.file, self.line, self.column, self.field = None, None, None, ""


class Registry(Generic[T]):
    """Objects of one kind by name. `kind` is what a user calls them ("dispatch policy")."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._objects: dict[str, T] = {}

    @overload
    def register(self, name: str) -> Callable[[P], P]: ...

    @overload
    def register(self, name: str, obj: P) -> P: ...

    def register(self, name: str, obj: Any = None) -> Any:
        """Register `obj` under `name`, or, without `obj`, return a decorator that does."""
        if obj is None:
            def decorate(target: P) -> P:
                return self.register(name, target)
            return decorate
        if not isinstance(name, str) or not name:
            raise ValueError(f"a {self.kind} is registered under a non-empty name, got {name!r}")
        old = self._objects.get(name)
        if old is not None and old is not obj and (origin(old) is None
                                                   or origin(old) != origin(obj)):
            raise ValueError(f"{self.kind} {name!r} is already registered as {describe(old)}; "
                             f"cannot register {describe(obj)} under the same name")
        self._objects[name] = obj
        return obj

    def problem(self, name: object) -> str | None:
        """What is wrong with `name` as the name of a registered object (None: nothing), with
        the closest known name: for callers that report it under a field of their own."""
        if name in self:
            return None
        known = self.names()
        close = difflib.get_close_matches(str(name), known, n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
        return f"unknown {self.kind} {name!r} ({hint}known: {', '.join(known) or 'none'})"

    def get(self, name: str) -> T:
        """The object registered as `name`; an unknown name is a ConfigError with a hint."""
        if name not in self:
            raise UnknownName(self.problem(name))
        return self._objects[name]

    __getitem__ = get

    def resolve(self, name_or_obj: str | T) -> T:
        """A name's registered object, or the object itself when one is given."""
        return self.get(name_or_obj) if isinstance(name_or_obj, str) else name_or_obj

    def names(self) -> tuple[str, ...]:
        """Every registered name, sorted."""
        return tuple(sorted(self._objects))

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and name in self._objects

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())

    def __len__(self) -> int:
        return len(self._objects)

    def __repr__(self) -> str:
        return f"Registry({self.kind!r}: {', '.join(self.names())})"


def origin(obj: object) -> str | None:
    """Where `obj` was defined ("module.Qualified.name"), the same across a reload of its
    module; None for an object that does not say (an instance)."""
    module, qualname = getattr(obj, "__module__", None), getattr(obj, "__qualname__", None)
    return f"{module}.{qualname}" if module and qualname else None


def describe(obj: object) -> str:
    """An object as a message names it: where it was defined, or its repr."""
    return origin(obj) or repr(obj)

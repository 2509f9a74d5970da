"""One name -> factory registry for every swappable part (control laws, switching rules, allocators,
navigation filters, actuation back-ends, vehicle models).

A part is a class (or any callable) satisfying its package's Protocol; the registry maps the name a
user types in a file or parameter to it. Its keys, in registration order, are the parameter specs'
`choices`, so the generated params reference and the refusals list them. An unknown name is refused
in one line: "unknown <kind> 'name'; choose from 'a', 'b', 'c'".

Adding a part is one file (the class) plus one line (`REGISTRY.register("name", Class)`), as Nav2
names its planners and robot_localization its filters.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from typing import Generic, TypeVar

T = TypeVar("T")


class UnknownName(LookupError, ValueError):  # noqa: N818 - reads as the condition it reports
    """A name no part is registered under (a ValueError too, so input checks refuse it in one line)."""

    def __str__(self) -> str:  # KeyError-style quoting would wrap the message in quotes
        return str(self.args[0]) if self.args else ""


class Registry(Mapping[str, T], Generic[T]):
    """Name -> factory, in registration order; `kind` names the part in messages ("allocator")."""

    def __init__(self, kind: str, entries: Mapping[str, T] | None = None,
                 error: type[Exception] = UnknownName) -> None:
        self.kind = kind
        self._error = error
        self._entries: dict[str, T] = {}
        for name, factory in (entries or {}).items():
            self.register(name, factory)

    def register(self, name: str, factory: T) -> T:
        """Add `factory` under `name` (a second registration of a name is a programming error)."""
        if name in self._entries:
            raise ValueError(f"{self.kind} '{name}' is already registered")
        self._entries[name] = factory
        return factory

    def unregister(self, name: str) -> None:
        """Remove `name` (tests that register a toy part clean up after themselves)."""
        self._entries.pop(name, None)

    def get_factory(self, name: object) -> T:
        """The factory of `name`, or the one-line refusal naming the registered choices."""
        if isinstance(name, str) and name in self._entries:
            return self._entries[name]
        raise self._error(self.unknown(name))

    def create(self, name: object, *args, **kwargs):  # noqa: ANN201 - whatever the factory builds
        """`factory(*args, **kwargs)` of the part registered as `name`."""
        factory: Callable = self.get_factory(name)  # type: ignore[assignment]
        return factory(*args, **kwargs)

    def unknown(self, name: object) -> str:
        """The refusal for a name nothing is registered under."""
        return f"unknown {self.kind} {name!r}; choose from {', '.join(map(repr, self._entries))}"

    def names(self) -> tuple[str, ...]:
        """The registered names in registration order: what a parameter spec's `choices` lists."""
        return tuple(self._entries)

    def __getitem__(self, name: str) -> T:
        return self._entries[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return f"Registry({self.kind!r}, {list(self._entries)})"

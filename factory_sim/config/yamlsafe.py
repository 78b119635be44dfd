"""Safe YAML reading that keeps line numbers and refuses hostile input.

Configuration files are read by composing the YAML node graph with PyYAML's safe loader (its
libyaml parser when installed), counting nodes and depth while composing, checking that graph
(size after alias expansion, cycles, tags) and only then turning it into plain values. Only
regular files are opened, without blocking, so a FIFO or a device is refused, not waited on.
Mappings and sequences become `YamlMap` / `YamlList`, which are ordinary dicts and lists that
also remember the file and the line of themselves and of each key or item, so that
errors found later can point at the offending line.
"""

from __future__ import annotations

import os
import stat
from typing import Any

import yaml
from yaml.composer import Composer
from yaml.constructor import SafeConstructor
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode
from yaml.resolver import Resolver

from factory_sim.errors import FactorySimError
from factory_sim.limits import MAX_YAML_NODES

try:   # libyaml parses ~6x faster; composing stays in Python, where the budgets are counted
    from yaml._yaml import CParser as _Parser
except ImportError:   # pragma: no cover - PyYAML without libyaml
    from yaml.parser import Parser
    from yaml.reader import Reader
    from yaml.scanner import Scanner

    class _Parser(Reader, Scanner, Parser):   # type: ignore[no-redef]
        def __init__(self, stream: str) -> None:
            Reader.__init__(self, stream)
            Scanner.__init__(self)
            Parser.__init__(self)

# Deepest nesting accepted: PyYAML composes recursively, so deeper input would exhaust the stack.
MAX_DEPTH = 100

_YAML = "tag:yaml.org,2002:"
_MERGE_TAG = _YAML + "merge"
_SCALAR_TAGS = {_YAML + name for name in ("null", "bool", "int", "float", "str", "timestamp")}
_ALLOWED_TAGS = {
    ScalarNode: _SCALAR_TAGS | {_MERGE_TAG},
    SequenceNode: {_YAML + "seq"},
    MappingNode: {_YAML + "map"},
}


class ConfigError(FactorySimError, ValueError):
    """A configuration problem, rendered as one line: ``FILE:LINE: field: what is wrong``.

    `file` is ``"<dict>"`` when the configuration did not come from a file, `line` is None when
    no line is known, and `field` is the dotted path of the offending field ("" if none).
    """

    def __init__(self, message: str, *, file: str | None = None, line: int | None = None,
                 column: int | None = None, field: str = "") -> None:
        self.file = file or "<dict>"
        self.line = line
        self.column = column
        self.field = field
        where = self.file if line is None else f"{self.file}:{line}"
        if line is not None and column is not None:
            where += f":{column}"
        super().__init__(f"{where}: " + " ".join(message.splitlines()))


class YamlMap(dict):
    """A mapping from YAML: `file`, its own `line`, and `lines` giving the line of each key."""

    def __init__(self, file: str, line: int) -> None:
        super().__init__()
        self.file = file
        self.line = line
        self.lines: dict[Any, int] = {}


class YamlList(list):
    """A sequence from YAML: `file`, its own `line`, and `lines[i]` giving the line of item i."""

    def __init__(self, file: str, line: int) -> None:
        super().__init__()
        self.file = file
        self.line = line
        self.lines: list[int] = []


def describe(value: Any) -> str:
    """Name a value's kind the way a YAML author thinks of it ("a mapping", "a list", ...)."""
    if value is None:
        return "null"
    for kind, name in ((bool, "a boolean"), (int, "an integer"), (float, "a float"),
                       (str, "a string"), (dict, "a mapping"), ((list, tuple), "a list")):
        if isinstance(value, kind):
            return name
    return f"a {type(value).__name__}"


def _line(node: Node) -> int:
    return node.start_mark.line + 1


def _show_tag(tag: str) -> str:
    return "!!" + tag[len(_YAML):] if tag.startswith(_YAML) else tag


class _Loader(Composer, SafeConstructor, Resolver, _Parser):
    """The safe loader with nesting and node-count limits enforced while composing, so an
    oversized document is refused before it is built."""

    def __init__(self, text: str, file: str, max_nodes: int = MAX_YAML_NODES) -> None:
        _Parser.__init__(self, text)
        SafeConstructor.__init__(self)
        Resolver.__init__(self)
        Composer.__init__(self)
        self.file = file
        self.depth = 0
        self.nodes = 0
        self.max_nodes = max_nodes

    def compose_node(self, parent: Node | None, index: Any) -> Node:
        self.depth += 1
        self.nodes += 1
        try:
            if self.depth > MAX_DEPTH or self.nodes > self.max_nodes:
                mark = self.peek_event().start_mark
                problem = (f"nested deeper than {MAX_DEPTH} levels" if self.depth > MAX_DEPTH
                           else f"more than MAX_YAML_NODES = {self.max_nodes:,} nodes")
                raise ConfigError(problem, file=self.file, line=mark.line + 1,
                                  column=mark.column + 1)
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1


def _children(node: Node) -> list[Node]:
    if isinstance(node, MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, SequenceNode):
        return list(node.value)
    return []


def _check(root: Node, file: str, max_nodes: int) -> None:
    """Refuse bad tags, cycles, and documents whose alias expansion is too big or too deep.

    The walk is iterative (aliases can chain nesting beyond the stack) and memoises size and
    depth per node, so it is linear in the composed graph however large the expansion would be.
    """
    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    open_nodes: set[int] = set()  # the nodes on the current path, to spot a node inside itself
    stack: list[tuple[Node, bool]] = [(root, False)]
    while stack:
        node, finished = stack.pop()
        key = id(node)
        if finished:
            open_nodes.discard(key)
            kids = _children(node)
            size[key] = 1 + sum(size[id(kid)] for kid in kids)
            depth[key] = 1 + max((depth[id(kid)] for kid in kids), default=0)
            if size[key] > max_nodes:
                raise ConfigError(f"document expands to more than MAX_YAML_NODES = "
                                  f"{max_nodes:,} nodes (alias bomb?)", file=file,
                                  line=_line(node))
            if depth[key] > MAX_DEPTH:
                raise ConfigError(f"nested deeper than {MAX_DEPTH} levels (through aliases)",
                                  file=file, line=_line(node))
            continue
        if key in size:
            continue
        if key in open_nodes:
            raise ConfigError("recursive alias: a node contains itself", file=file,
                              line=_line(node))
        if node.tag not in _ALLOWED_TAGS[type(node)]:
            raise ConfigError(f"unsupported YAML tag '{_show_tag(node.tag)}'", file=file,
                              line=_line(node))
        open_nodes.add(key)
        stack.append((node, True))
        stack.extend((kid, False) for kid in _children(node) if id(kid) not in size)


class _Converter:
    """Turns a checked node graph into plain values; aliased nodes are converted once and shared."""

    def __init__(self, loader: _Loader, file: str) -> None:
        self.loader = loader
        self.file = file
        self.done: dict[int, Any] = {}

    def value(self, node: Node) -> Any:
        key = id(node)
        if key not in self.done:
            if isinstance(node, MappingNode):
                self.done[key] = self.mapping(node)
            elif isinstance(node, SequenceNode):
                self.done[key] = self.sequence(node)
            else:
                self.done[key] = self.scalar(node)
        return self.done[key]

    def scalar(self, node: ScalarNode) -> Any:
        try:
            return self.loader.construct_object(node)
        # PyYAML's scalar constructors raise these when a value does not fit an explicit tag,
        # e.g. `!!int abc` or `!!timestamp soon`.
        except (ValueError, LookupError, TypeError, AttributeError):
            raise ConfigError(f"cannot read {node.value!r} as {_show_tag(node.tag)}",
                              file=self.file, line=_line(node)) from None

    def sequence(self, node: SequenceNode) -> YamlList:
        result = YamlList(self.file, _line(node))
        for item in node.value:
            result.append(self.value(item))
            result.lines.append(_line(item))
        return result

    def mapping(self, node: MappingNode) -> YamlMap:
        result = YamlMap(self.file, _line(node))
        merged: list[YamlMap] = []
        for key_node, value_node in node.value:
            if key_node.tag == _MERGE_TAG:
                merged.extend(self.merge_sources(value_node))
                continue
            if not isinstance(key_node, ScalarNode):
                raise ConfigError("mapping keys must be plain values, not lists or mappings",
                                  file=self.file, line=_line(key_node))
            key = self.value(key_node)
            if key in result:
                raise ConfigError(f"duplicate key {key!r} (first at line {result.lines[key]}, "
                                  f"again at line {_line(key_node)})",
                                  file=self.file, line=_line(key_node))
            result[key] = self.value(value_node)
            result.lines[key] = _line(key_node)
        # `<<: *defaults` fills in keys not given explicitly; earlier sources win, as in YAML.
        for source in merged:
            for key, value in source.items():
                if key not in result:
                    result[key] = value
                    result.lines[key] = source.lines[key]
        return result

    def merge_sources(self, node: Node) -> list[YamlMap]:
        nodes = node.value if isinstance(node, SequenceNode) else [node]
        if not all(isinstance(n, MappingNode) for n in nodes):
            raise ConfigError("'<<' must be given a mapping or a list of mappings",
                              file=self.file, line=_line(node))
        return [self.value(n) for n in nodes]


def read_text(file: str, max_bytes: int, limit: str | None = None,
              error: type[ConfigError] = ConfigError) -> str:
    """The UTF-8 text of a regular file of at most `max_bytes` (`limit` names that bound in
    the message); too large, not UTF-8 or not a regular file is a one-line `error`."""
    data = read_regular(file, max_bytes)
    if len(data) > max_bytes:
        bound = f"the limit of {max_bytes}" if limit is None else f"{limit} = {max_bytes:,}"
        raise error(f"file is larger than {bound} bytes", file=file)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise error("file is not valid UTF-8", file=file,
                    line=data.count(b"\n", 0, err.start) + 1) from None


def read_regular(file: str, max_bytes: int) -> bytes:
    """The first `max_bytes` + 1 bytes of a regular file; anything else is a `ConfigError`.

    The file is opened without blocking and checked on its descriptor, so a FIFO (which would
    wait for a writer) or a device (which may never end) is refused at once.
    """
    try:
        fd = os.open(file, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as err:
        raise ConfigError(f"cannot read file: {err.strerror}", file=file) from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        kind = "a folder" if stat.S_ISDIR(mode) else "not a regular file"
        raise ConfigError(f"cannot read file: {kind}", file=file)
    with os.fdopen(fd, "rb") as stream:
        try:
            return stream.read(max_bytes + 1)
        except OSError as err:
            raise ConfigError(f"cannot read file: {err.strerror}", file=file) from None


def load_yaml(path: str | os.PathLike[str], *, max_bytes: int = 1_000_000,
              max_nodes: int = MAX_YAML_NODES) -> YamlMap:
    """Read a YAML file whose top level is a mapping, refusing anything unsafe or malformed.

    Every refusal is a one-line `ConfigError`; nothing is constructed until the composed
    document has passed the size, depth, cycle and tag checks.
    """
    file = os.fspath(path)
    text = read_text(file, max_bytes)
    try:
        loader = _Loader(text, file, max_nodes)
        root = loader.get_single_node()
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        problem = ", ".join(part for part in (err.context, err.problem) if part)
        raise ConfigError(problem, file=file, line=mark.line + 1, column=mark.column + 1) from None
    except yaml.reader.ReaderError as err:
        at = err.position
        raise ConfigError(f"unacceptable character #x{err.character:04x}: {err.reason}",
                          file=file, line=text.count("\n", 0, at) + 1,
                          column=at - text.rfind("\n", 0, at)) from None
    if root is None:
        raise ConfigError("file is empty (expected a mapping)", file=file)
    _check(root, file, max_nodes)
    tree = _Converter(loader, file).value(root)
    if not isinstance(tree, YamlMap):
        raise ConfigError(f"top level must be a mapping, got {describe(tree)}", file=file,
                          line=_line(root))
    return tree

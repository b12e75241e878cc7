"""Reading config files safely: YAML text of bounded size, depth and expanded size.

``load(path)`` returns ``(data, text)`` or raises ``ConfigFileError`` with one line that
names the file (and line:column where there is one), what is wrong and what is allowed.
What it refuses, before anything else looks at the data:

* anything but a regular file (a directory, a FIFO, ``/dev/zero``): opened without
  blocking and checked with ``fstat``, so a FIFO never hangs the command;
* a file larger than ``limits.MAX_CONFIG_BYTES``, checked before parsing;
* bytes that are not UTF-8 text, NUL bytes, an empty file or one with only comments;
* nesting deeper than ``limits.MAX_YAML_DEPTH`` (no ``RecursionError``), counted with
  every alias expanded;
* more than ``limits.MAX_YAML_VALUES`` values with every alias expanded (alias bombs):
  each node's expanded size is computed once, when it is composed, so a bomb is refused
  in time and memory proportional to its text, wherever it sits (``sweep:`` included);
* an alias inside the node it refers to (a recursive structure);
* a mapping that gives the same key twice (YAML says keys are unique; PyYAML would keep
  the last one silently).
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Any

import yaml
from yaml.composer import Composer
from yaml.constructor import SafeConstructor
from yaml.resolver import Resolver

from .limits import MAX_CONFIG_BYTES, MAX_YAML_DEPTH, MAX_YAML_VALUES


class ConfigFileError(ValueError):
    """A config file that cannot be read as YAML; the message names the file."""


class _Refused(yaml.YAMLError):
    def __init__(self, problem: str, mark):
        super().__init__(problem)
        self.problem, self.problem_mark = problem, mark


_FILE_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def _kind(mode: int) -> str:
    return next((name for test, name in _FILE_KINDS if test(mode)), "not a regular file")


def read_bytes(path: str | Path, max_bytes: int = MAX_CONFIG_BYTES) -> bytes:
    """The bytes of the regular file ``path`` (at most ``max_bytes``), never blocking."""
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise ConfigFileError(f"{path}: no such file") from None
    except OSError as exc:
        raise ConfigFileError(f"{path}: cannot read the file: {exc.strerror}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise ConfigFileError(
                f"{path}: is {_kind(info.st_mode)}, not a file; give a YAML config file"
            )
        if info.st_size > max_bytes:
            raise ConfigFileError(_too_big(path, info.st_size, max_bytes))
        chunks, size = [], 0
        while size <= max_bytes:
            chunk = os.read(fd, max_bytes + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        raise ConfigFileError(f"{path}: cannot read the file: {exc.strerror}") from None
    finally:
        os.close(fd)
    if size > max_bytes:  # grew while we read it
        raise ConfigFileError(_too_big(path, size, max_bytes))
    return b"".join(chunks)


def _too_big(path: Path, size: int, max_bytes: int) -> str:
    return (
        f"{path}: is {size:,} bytes; a config file may have at most {max_bytes:,} bytes"
        f" ({max_bytes / 2**20:g} MiB)"
    )


def decode(data: bytes, source: str) -> str:
    """UTF-8 text of ``data``; ``ConfigFileError`` for binary or empty input."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigFileError(
            f"{source}: is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset"
            f" {exc.start}); a config is a YAML text file"
        ) from None
    if "\x00" in text:
        raise ConfigFileError(
            f"{source}: contains a NUL byte at offset {text.index(chr(0))}: a binary file,"
            " not YAML text"
        )
    return text


class _Bounded:
    """Composer and constructor hooks: bounded depth and expanded size, unique keys."""

    def _start_bounds(self) -> None:
        self._nesting = 0
        self._measured: dict[int, tuple[int, int]] = {}  # id(node) -> (values, depth)

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            target = self.anchors.get(event.anchor)
            if target is not None and id(target) not in self._measured:
                raise _Refused(
                    f"the alias *{event.anchor} is inside the node it refers to (a recursive"
                    " structure)",
                    event.start_mark,
                )
            return super().compose_node(parent, index)
        self._nesting += 1
        try:
            if self._nesting > MAX_YAML_DEPTH:
                raise _Refused(
                    f"nested more than {MAX_YAML_DEPTH} levels deep", self.peek_event().start_mark
                )
            node = super().compose_node(parent, index)
        finally:
            self._nesting -= 1
        self._measure(node)
        return node

    def _measure(self, node) -> None:
        if isinstance(node, yaml.MappingNode):
            children = [n for pair in node.value for n in pair]
        elif isinstance(node, yaml.SequenceNode):
            children = node.value
        else:
            children = []
        sizes = [self._measured[id(c)] for c in children]
        values = 1 + sum(s for s, _ in sizes)
        depth = 1 + max((d for _, d in sizes), default=0)
        if values > MAX_YAML_VALUES:
            raise _Refused(
                f"more than {MAX_YAML_VALUES:,} values once its aliases are expanded"
                " (an alias bomb?)",
                node.start_mark,
            )
        if depth > MAX_YAML_DEPTH:
            raise _Refused(
                f"nested more than {MAX_YAML_DEPTH} levels deep once its aliases are expanded",
                node.start_mark,
            )
        self._measured[id(node)] = (values, depth)

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, Any] = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.setdefault(key, key_node)
                except TypeError:
                    continue  # unhashable: the base constructor says so
                if first is not key_node:
                    raise _Refused(
                        f"duplicate key {key!r} (first given on line {first.start_mark.line + 1})",
                        key_node.start_mark,
                    )
        return super().construct_mapping(node, deep=deep)


try:  # libyaml's parser (4x faster) under PyYAML's composer, where the bounds are checked
    from yaml._yaml import CParser
except ImportError:  # pragma: no cover - PyYAML built without libyaml
    CParser = None

if CParser is not None:

    class SafeLoader(_Bounded, Composer, CParser, SafeConstructor, Resolver):
        """PyYAML's safe loader (on libyaml) with bounded depth and size, unique keys."""

        def __init__(self, stream):
            CParser.__init__(self, stream)
            Composer.__init__(self)
            SafeConstructor.__init__(self)
            Resolver.__init__(self)
            self._start_bounds()

else:  # pragma: no cover

    class SafeLoader(_Bounded, yaml.SafeLoader):
        """PyYAML's safe loader with bounded depth and size, unique keys."""

        def __init__(self, stream):
            yaml.SafeLoader.__init__(self, stream)
            self._start_bounds()


def parse(text: str, source: str) -> Any:
    """The YAML document in ``text`` (``ConfigFileError`` naming ``source`` and line)."""
    loader = SafeLoader(text)
    try:
        return loader.get_single_data()
    except yaml.YAMLError as exc:
        raise ConfigFileError(_where(source, exc)) from None
    except (ValueError, OverflowError) as exc:  # e.g. an integer of 10^5 digits
        problem = str(exc).split(";")[0]
        raise ConfigFileError(f"{source}: a value that cannot be represented: {problem}") from None
    finally:
        loader.dispose()


def _where(source: str, exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None)
    where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark else source
    problem = getattr(exc, "problem", None) or str(exc)
    kind = "refused" if isinstance(exc, _Refused) else "malformed YAML"
    return f"{where}: {kind}: {problem}"


def load(path: str | Path) -> tuple[Any, str]:
    """``(data, text)`` of the config file ``path`` (see the module docstring)."""
    source = str(path)
    text = decode(read_bytes(path), source)
    data = parse(text, source)
    if data is None:
        raise ConfigFileError(
            f"{source}: is empty (no YAML content); a scenario needs at least bearing,"
            " operating and simulation (see `bearing schema`)"
        )
    return data, text

"""The one front door for YAML input (experiment files and ``--set`` values): bounded and safe.

* only regular files are read (a FIFO, a device or a directory is refused before it is opened), at
  most MAX_BYTES, UTF-8 (a BOM is accepted);
* PyYAML's *safe* loader, with bounds checked while the document is composed: nesting deeper than
  MAX_DEPTH, more than MAX_ALIASES aliases, an alias inside the node it names (``&a [*a]``), or a
  document whose aliases expand to more than MAX_EXPANDED nodes (alias bombs), or more than MAX_NODES
  written nodes (a 200 000-item list) are refused at the offending line, in about a second at most;
* a constructor's error (``!!int x``, ``!!float abc``, ``!!bool maybe``) becomes a located error too;
* merge keys follow YAML 1.1: ``<<: *base`` then ``K_d: 200`` overrides the merged ``K_d`` (the merged
  entries a mapping overrides are dropped from the node, so only keys written twice are duplicates).

Every refusal is a :class:`YamlInputError` with ``line``, ``column`` (1-based; 0 when the whole
file is meant) and a message.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Any

import yaml

from sdlrun.errors import shown

__all__ = ["MAX_ALIASES", "MAX_BYTES", "MAX_DEPTH", "MAX_EXPANDED", "MAX_NODES", "YamlInputError",
           "compose_and_load", "load_value", "read_text_file"]

MAX_BYTES = 1_000_000
MAX_DEPTH = 64
MAX_ALIASES = 200
MAX_EXPANDED = 100_000
MAX_NODES = 20_000  # written nodes (scalars, lists, mappings); the shipped configs have under 400
_MERGE_TAG = "tag:yaml.org,2002:merge"


class YamlInputError(Exception):
    """A refused YAML input, at ``line``:``column`` (0, 0: the file as a whole)."""

    def __init__(self, line: int, column: int, message: str):
        super().__init__(message)
        self.line, self.column, self.message = line, column, message


def read_text_file(path: Path, max_bytes: int = MAX_BYTES) -> str:
    """The text of a regular file (UTF-8, BOM allowed), refusing anything else without blocking."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise YamlInputError(0, 0, "no such file") from None
    except OSError as e:
        raise YamlInputError(0, 0, f"cannot read: {e.strerror}") from None
    if stat.S_ISDIR(st.st_mode):
        raise YamlInputError(0, 0, "is a directory, expected a YAML file")
    if not stat.S_ISREG(st.st_mode):
        raise YamlInputError(0, 0, "not a regular file (a pipe, socket or device is not read)")
    if st.st_size > max_bytes:
        raise YamlInputError(0, 0, f"{st.st_size} bytes: larger than the {max_bytes} a config may have")
    try:
        with open(path, "rb") as f:
            raw = f.read(max_bytes + 1)
    except OSError as e:
        raise YamlInputError(0, 0, f"cannot read: {e.strerror}") from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise YamlInputError(0, 0, f"not UTF-8 text (byte {e.start})") from None


def _at(mark, message: str) -> YamlInputError:
    return YamlInputError(mark.line + 1, mark.column + 1, message) if mark is not None else YamlInputError(0, 0,
                                                                                                          message)


class _BoundedLoader(yaml.SafeLoader):
    """SafeLoader that counts depth and aliases while composing and locates constructor errors."""

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0
        self._aliases = 0
        self._nodes = 0
        self._open_anchors: set[str] = set()

    def compose_node(self, parent, index):
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                raise _at(event.start_mark, f"more than {MAX_ALIASES} aliases")
            if event.anchor in self._open_anchors:
                raise _at(event.start_mark, f"alias *{event.anchor} is inside the node it names (recursive)")
            return super().compose_node(parent, index)
        self._depth += 1
        self._nodes += 1
        if self._nodes > MAX_NODES:
            raise _at(event.start_mark, f"more than {MAX_NODES} YAML nodes (values, lists and mappings "
                      "together); a config has a few hundred")
        if self._depth > MAX_DEPTH:
            raise _at(event.start_mark, f"nested deeper than {MAX_DEPTH} levels")
        anchor = getattr(event, "anchor", None)
        if anchor:
            self._open_anchors.add(anchor)
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1
            if anchor:
                self._open_anchors.discard(anchor)

    def flatten_mapping(self, node):
        """PyYAML's merge (merged entries first, then the mapping's own), keeping of each merged key
        only the entry that wins: the mapping's own, else the first-listed merged mapping's."""
        own = sum(1 for k, _ in node.value if k.tag != _MERGE_TAG)
        super().flatten_mapping(node)
        cut = len(node.value) - own
        merged, rest = node.value[:cut], node.value[cut:]
        if merged:
            taken = {k.value for k, _ in rest if isinstance(k, yaml.ScalarNode)}
            kept = []
            for k, v in reversed(merged):  # the later entries win in construction
                key = k.value if isinstance(k, yaml.ScalarNode) else None
                if key is None or key not in taken:
                    kept.append((k, v))
                    if key is not None:
                        taken.add(key)
            node.value = kept[::-1] + rest

    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep)
        except yaml.YAMLError:
            raise
        except (ValueError, TypeError, OverflowError, RecursionError, KeyError, IndexError, AttributeError):
            tag = node.tag.rsplit(':', 1)[-1]
            value = node.value if isinstance(node.value, str) else ""
            raise _at(node.start_mark, f"cannot read {tag} value {shown(value, 60)!r}: not a valid {tag}") from None


def _expanded_size(node, memo: dict[int, int]) -> int:
    """Nodes after every alias is expanded (a DAG walk: each distinct node is sized once)."""
    key = id(node)
    if key in memo:
        return memo[key]
    memo[key] = 1  # provisional (recursion was refused while composing)
    if isinstance(node, yaml.MappingNode):
        size = 1 + sum(_expanded_size(k, memo) + _expanded_size(v, memo) for k, v in node.value)
    elif isinstance(node, yaml.SequenceNode):
        size = 1 + sum(_expanded_size(v, memo) for v in node.value)
    else:
        size = 1
    memo[key] = min(size, MAX_EXPANDED + 1)
    return memo[key]


def compose_and_load(text: str) -> tuple[yaml.Node | None, Any]:
    """(the composed node, for line numbers; the constructed data) of one YAML document."""
    try:
        loader = _BoundedLoader(text)
    except yaml.reader.ReaderError as e:
        line = text.count("\n", 0, e.position) + 1
        col = e.position - (text.rfind("\n", 0, e.position) + 1) + 1
        raise YamlInputError(line, col, f"not valid YAML: {e.reason} (character {e.character!r})") from None
    try:
        node = loader.get_single_node()
        if node is not None and _expanded_size(node, {}) > MAX_EXPANDED:
            raise _at(node.start_mark, f"aliases expand the document past {MAX_EXPANDED} nodes")
        data = loader.construct_document(node) if node is not None else None
    except yaml.MarkedYAMLError as e:
        m = e.problem_mark or e.context_mark
        raise _at(m, f"not valid YAML: {e.problem or e.context}") from None
    except yaml.YAMLError as e:
        raise YamlInputError(0, 0, f"not valid YAML: {e}") from None
    finally:
        loader.dispose()
    return node, data


def load_value(text: str) -> Any:
    """A ``--set`` value (a YAML scalar or flow value) through the same bounds."""
    return compose_and_load(text)[1]

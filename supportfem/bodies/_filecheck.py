"""Cheap structural checks of surface files before meshio reads them.

meshio reports a truncated or malformed file by whatever its parser hit first ("IndexError: list
index out of range", "buffer size must be a multiple of element size", a ``sys.exit``), and a
header that declares far more data than the file holds makes it allocate for the declared size.
:func:`file_problem` reads only the header (and the size or the last lines) of PLY, STL, OBJ and
VTU files and returns a sentence naming the problem — above all truncation — or ``""`` when it
sees none (meshio then reads the file and reports anything else).
"""

from __future__ import annotations

import struct
from pathlib import Path

__all__ = ["file_problem"]

_PLY_SIZES = {
    "char": 1, "int8": 1, "uchar": 1, "uint8": 1,
    "short": 2, "int16": 2, "ushort": 2, "uint16": 2,
    "int": 4, "int32": 4, "uint": 4, "uint32": 4, "float": 4, "float32": 4,
    "double": 8, "float64": 8,
}

#: Bytes of a PLY header read at most (real headers are a few hundred bytes).
_HEADER_LIMIT = 1 << 16


def file_problem(path: Path, file_format: str | None) -> str:
    """A sentence describing a structural problem of the surface file ``path``, or ``""``."""
    fmt = (file_format or path.suffix.lstrip(".")).lower()
    try:
        if fmt == "ply":
            return _ply_problem(path)
        if fmt == "stl":
            return _stl_problem(path)
        if fmt == "obj":
            return _obj_problem(path)
        if fmt == "vtu":
            return _vtu_problem(path)
    except OSError as exc:
        return f"it cannot be read ({exc})"
    return ""


def _ply_problem(path: Path) -> str:
    with path.open("rb") as fh:
        head = fh.read(_HEADER_LIMIT)
    if not head.startswith(b"ply"):
        return "it does not start with 'ply' (not a PLY file)"
    end = head.find(b"end_header")
    if end < 0:
        return "its header ends before the 'end_header' line (the file is truncated or not a PLY file)"
    nl = head.find(b"\n", end)
    if nl < 0:
        return "it ends right after the 'end_header' line: the file is truncated (no vertex or face data)"
    header = head[:end].decode("latin-1").splitlines()
    data_start = nl + 1
    fmt = ""
    elements: list[tuple[str, int, list[tuple[str, ...]]]] = []
    for line in header:
        words = line.split()
        if not words:
            continue
        if words[0] == "format" and len(words) >= 2:
            fmt = words[1]
        elif words[0] == "element":
            if len(words) != 3 or not words[2].isdigit():
                return f"its header line {line.strip()!r} is malformed (expected 'element <name> <count>')"
            elements.append((words[1], int(words[2]), []))
        elif words[0] == "property" and elements:
            elements[-1][2].append(tuple(words[1:]))
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        return f"its header declares the unknown format {fmt!r}"
    plural = {"vertex": "vertices", "face": "faces", "edge": "edges"}
    counts = ", ".join(f"{n:,} {plural.get(name, name + ' elements')}" for name, n, _ in elements)
    size = path.stat().st_size
    if fmt == "ascii":
        return _ply_ascii_problem(path, data_start, elements, counts)
    need = 0
    for name, n, props in elements:
        row = 0
        for prop in props:
            if len(prop) >= 4 and prop[0] == "list":
                count_size, item_size = _PLY_SIZES.get(prop[1], 0), _PLY_SIZES.get(prop[2], 0)
                if not count_size or not item_size:
                    return f"its header has a list property of unknown type {' '.join(prop)!r}"
                row += count_size + (3 * item_size if name == "face" else 0)
            elif len(prop) >= 2:
                if prop[0] not in _PLY_SIZES:
                    return f"its header has a property of unknown type {' '.join(prop)!r}"
                row += _PLY_SIZES[prop[0]]
        need += n * row
    have = size - data_start
    if have < need:
        return (
            f"the file is truncated: its header declares {counts}, at least {need:,} bytes of binary data, "
            f"but only {have:,} bytes follow the header"
        )
    return ""


def _ply_ascii_problem(path: Path, data_start: int, elements: list[tuple[str, int, list[tuple[str, ...]]]],
                       counts: str) -> str:
    need = sum(n for _, n, _ in elements)
    size = path.stat().st_size
    if size - data_start < 2 * need:  # every row has at least one value and a line break
        return (
            f"the file is truncated: its header declares {counts} ({need:,} data lines) but only "
            f"{size - data_start:,} bytes follow the header"
        )
    with path.open("rb") as fh:
        fh.seek(data_start)
        lines = [ln for ln in fh.read().split(b"\n") if ln.strip()]
    if len(lines) < need:
        return (
            f"the file is truncated: its header declares {counts} ({need:,} data lines) but only "
            f"{len(lines):,} lines follow the header"
        )
    last_name, _, last_props = elements[-1] if elements else ("", 0, [])
    if lines and last_props and len(lines) == need:
        words = lines[-1].split()
        fixed = sum(1 for p in last_props if p[0] != "list")
        lists = [p for p in last_props if p[0] == "list"]
        short = len(words) < fixed
        if lists and not short and len(words) > fixed:
            try:
                short = len(words) < fixed + 1 + int(float(words[fixed]))
            except ValueError:
                short = False
        if short:
            text = lines[-1].decode("latin-1")[:60]
            return f"the file is truncated: its last {last_name} line {text!r} is incomplete"
    return ""


def _stl_problem(path: Path) -> str:
    size = path.stat().st_size
    with path.open("rb") as fh:
        head = fh.read(84)
        ascii_start = head.lstrip()[:5].lower() == b"solid"
        if size >= 84:
            (n_facets,) = struct.unpack("<I", head[80:84])
            if size == 84 + 50 * n_facets:
                return ""  # a complete binary STL (whatever its header says)
            if not ascii_start:
                return (
                    f"the binary STL file is truncated or corrupt: its header declares {n_facets:,} facets "
                    f"({84 + 50 * n_facets:,} bytes) but the file has {size:,} bytes"
                )
        elif not ascii_start:
            return f"it is too short for a binary STL file ({size} bytes; the header alone has 84)"
        fh.seek(max(0, size - 1024))
        tail = fh.read().lower()
    if b"endsolid" not in tail:
        return "the ASCII STL file ends without its 'endsolid' line: the file is truncated"
    return ""


def _obj_problem(path: Path) -> str:
    size = path.stat().st_size
    with path.open("rb") as fh:
        fh.seek(max(0, size - 4096))
        tail = fh.read()
    lines = [ln.strip() for ln in tail.split(b"\n") if ln.strip()]
    if not lines:
        return ""
    last = lines[-1].split()
    text = lines[-1].decode("latin-1")[:60]
    if last[0] == b"f" and len(last) < 4:
        return f"the file is truncated: its last face line {text!r} has fewer than 3 vertices"
    if last[0] == b"v" and len(last) < 4:
        return f"the file is truncated: its last vertex line {text!r} has fewer than 3 coordinates"
    return ""


def _vtu_problem(path: Path) -> str:
    size = path.stat().st_size
    with path.open("rb") as fh:
        fh.seek(max(0, size - 256))
        tail = fh.read()
    if b"</VTKFile>" not in tail:
        return "the XML ends without its closing '</VTKFile>' tag: the file is truncated"
    return ""

"""Read and write LAMMPS data files of ``atom_style sphere`` (``write_data`` output).

The benchmark beds (``shared/bench/bed*_settled.data``) are such files, so a
grainflow run and a LAMMPS run of the same scene can start from exactly the same
configuration.  Only what a 2D granular bed needs is supported: the header
counts and box, an ``Atoms`` section in the sphere style
(``id type diameter density x y z [ix iy iz]``) and an optional ``Velocities``
section (``id vx vy vz wx wy wz``).  Other sections (``Masses``, ``Pair Coeffs``,
...) are skipped.  Comments (``#`` to the end of a line) and blank lines may
appear anywhere; the first line is the title, as in LAMMPS.

The ``density`` column follows LAMMPS's 3D convention (mass / (pi d^3 / 6)); the
project itself uses m = d^2 (areal density 4/pi) and ignores it.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, field

import numpy as np

#: header keywords with one integer count
_COUNT_KEYS = ("atoms", "atom types", "bonds", "bond types", "angles", "angle types",
               "dihedrals", "dihedral types", "impropers", "improper types",
               "extra bond per atom", "extra angle per atom", "extra dihedral per atom",
               "extra improper per atom", "extra special per atom", "ellipsoids",
               "lines", "triangles", "bodies")

#: section names whose body is skipped (one line per entity, or per type)
_KNOWN_SECTIONS = ("Atoms", "Velocities", "Masses", "Ellipsoids", "Lines", "Triangles",
                   "Bodies", "Bonds", "Angles", "Dihedrals", "Impropers",
                   "Pair Coeffs", "PairIJ Coeffs", "Bond Coeffs", "Angle Coeffs",
                   "Dihedral Coeffs", "Improper Coeffs", "BondBond Coeffs",
                   "BondAngle Coeffs", "MiddleBondTorsion Coeffs", "EndBondTorsion Coeffs",
                   "AngleTorsion Coeffs", "AngleAngleTorsion Coeffs", "BondBond13 Coeffs",
                   "AngleAngle Coeffs")


@dataclass
class LammpsData:
    """Contents of an ``atom_style sphere`` data file, sorted by atom id.

    Arrays have shape (N,): ``ids`` (int64), ``type`` (int32), ``diameter``,
    ``density`` (LAMMPS 3D mass density), ``x, y, z`` (positions), ``image``
    (int32, shape (N, 3), periodic image flags, zero when absent), ``vx, vy, vz``,
    ``omega`` (angular velocity about z; ``wx, wy`` are dropped).  ``box`` is
    ``(xlo, xhi, ylo, yhi, zlo, zhi)``; ``title`` the first line; ``n_types`` the
    header's atom-type count.
    """

    ids: np.ndarray
    type: np.ndarray
    diameter: np.ndarray
    density: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    vz: np.ndarray
    omega: np.ndarray
    box: tuple
    n_types: int
    title: str = ""
    image: np.ndarray = field(default=None)

    @property
    def n(self):
        """Number of atoms."""
        return len(self.ids)

    @property
    def Lx(self):
        """Box length along x (the periodic direction of the beds)."""
        return self.box[1] - self.box[0]


def _strip(line):
    """A line without its comment and surrounding blanks."""
    return line.split("#", 1)[0].strip()


def _fail(path, lineno, msg):
    raise ValueError(f"{path}:{lineno}: {msg}")


def read_lammps_data(path):
    """Read an ``atom_style sphere`` LAMMPS data file.

    path: file written by LAMMPS ``write_data`` (or by :func:`write_lammps_data`).
    Returns a :class:`LammpsData`, atoms sorted by id.  A missing ``Velocities``
    section means zero velocities (as in LAMMPS).  Raises FileNotFoundError when
    the file is absent and ValueError naming the file and line for anything
    malformed: a non-sphere ``Atoms`` style, wrong column counts, numbers that
    do not parse, duplicate or unknown atom ids, a count that does not match the
    header, a missing box or ``Atoms`` section.
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"LAMMPS data file not found: {path}")
    with open(path, encoding="utf-8", errors="replace") as fh:
        lines = fh.read().splitlines()
    if not lines:
        raise ValueError(f"{path}: empty file, expected a LAMMPS data file")
    title = lines[0].strip()
    counts = {}
    box = {}
    atoms_rows = None
    vel_rows = None
    i = 1
    nlines = len(lines)
    # header: until the first section name
    while i < nlines:
        text = _strip(lines[i])
        if not text:
            i += 1
            continue
        if _section_name(text) is not None:
            break
        words = text.split()
        low = " ".join(words[1:]).lower()
        if low in _COUNT_KEYS:
            try:
                counts[low] = int(words[0])
            except ValueError:
                _fail(path, i + 1, f"count {words[0]!r} for '{low}' is not an integer")
        elif len(words) == 4 and words[2] in ("xlo", "ylo", "zlo") and words[3] == words[2][0] + "hi":
            try:
                box[words[2][0]] = (float(words[0]), float(words[1]))
            except ValueError:
                _fail(path, i + 1, f"box bounds {words[0]!r} {words[1]!r} are not numbers")
        elif len(words) == 6 and words[3:] == ["xy", "xz", "yz"]:
            tilt = [float(w) for w in words[:3]]
            if any(tilt):
                _fail(path, i + 1, f"triclinic box (tilt {tilt}) not supported: allowed only 0 0 0")
        else:
            _fail(path, i + 1, f"unrecognised header line {text!r}")
        i += 1
    for axis in "xyz":
        if axis not in box:
            _fail(path, i + 1, f"header has no '{axis}lo {axis}hi' line before the first section")
        lo, hi = box[axis]
        if not hi > lo:
            _fail(path, i + 1, f"box {axis}hi = {hi} must exceed {axis}lo = {lo}")
    if "atoms" not in counts:
        _fail(path, i + 1, "header has no 'N atoms' line")
    natoms = counts["atoms"]
    if natoms < 0:
        _fail(path, 2, f"atoms = {natoms} must be >= 0")
    # sections
    while i < nlines:
        raw = lines[i]
        text = _strip(raw)
        if not text:
            i += 1
            continue
        name = _section_name(text)
        if name is None:
            _fail(path, i + 1, f"expected a section name, found {text!r}")
        head_line = i + 1
        if name == "Atoms" and "#" in raw:
            style = raw.split("#", 1)[1].strip().split()
            if style and style[0] != "sphere":
                _fail(path, head_line, f"Atoms section has style '{style[0]}': allowed only 'sphere'")
        nrows = _section_rows(name, counts)
        rows, i = _read_rows(path, lines, i + 1, nrows, name)
        if name == "Atoms":
            if atoms_rows is not None:
                _fail(path, head_line, "second Atoms section")
            atoms_rows = rows
        elif name == "Velocities":
            if vel_rows is not None:
                _fail(path, head_line, "second Velocities section")
            vel_rows = rows
    if atoms_rows is None:
        raise ValueError(f"{path}: no Atoms section (header declares {natoms} atoms)")
    return _assemble(path, title, counts, box, atoms_rows, vel_rows)


def _section_name(text):
    """The section a (comment-free) line opens, or None."""
    for name in _KNOWN_SECTIONS:
        if text == name:
            return name
    return None


def _section_rows(name, counts):
    """How many data lines the section holds, from the header counts."""
    per_type = {"Masses": "atom types", "Pair Coeffs": "atom types",
                "Bond Coeffs": "bond types", "Angle Coeffs": "angle types",
                "Dihedral Coeffs": "dihedral types", "Improper Coeffs": "improper types"}
    if name in ("Atoms", "Velocities"):
        return counts.get("atoms", 0)
    if name in per_type:
        return counts.get(per_type[name], 0)
    if name == "PairIJ Coeffs":
        nt = counts.get("atom types", 0)
        return nt * (nt + 1) // 2
    key = {"Bonds": "bonds", "Angles": "angles", "Dihedrals": "dihedrals",
           "Impropers": "impropers", "Ellipsoids": "ellipsoids", "Lines": "lines",
           "Triangles": "triangles", "Bodies": "bodies"}.get(name)
    if key is not None:
        return counts.get(key, 0)
    return counts.get("atom types", 0)


def _read_rows(path, lines, i, nrows, name):
    """Read ``nrows`` non-blank data lines from line index ``i``.

    Returns (list of (lineno, words), next index).
    """
    rows = []
    nlines = len(lines)
    while len(rows) < nrows:
        if i >= nlines:
            raise ValueError(f"{path}:{nlines}: {name} section ends after {len(rows)} of "
                             f"{nrows} lines (file truncated?)")
        text = _strip(lines[i])
        if text:
            if _section_name(text) is not None:
                _fail(path, i + 1, f"{name} section has {len(rows)} lines, header declares {nrows}")
            rows.append((i + 1, text.split()))
        i += 1
    return rows, i


def _parse_columns(path, rows, ncols_allowed, what):
    """Rows -> float array (nrows, ncols); checks every line's column count."""
    out = []
    for lineno, words in rows:
        if len(words) not in ncols_allowed:
            allowed = " or ".join(str(c) for c in ncols_allowed)
            _fail(path, lineno, f"{what} line has {len(words)} columns: allowed {allowed}")
        try:
            out.append([float(w) for w in words])
        except ValueError:
            _fail(path, lineno, f"{what} line has a value that is not a number: {' '.join(words)!r}")
    return out


def _assemble(path, title, counts, box, atoms_rows, vel_rows):
    natoms = counts["atoms"]
    ntypes = counts.get("atom types", 0)
    # sphere: id type diameter density x y z (+ 3 image flags)
    vals = _parse_columns(path, atoms_rows, (7, 10), "Atoms (sphere: id type diameter density x y z [ix iy iz])")
    full = np.zeros((natoms, 10))
    for k, v in enumerate(vals):
        full[k, :len(v)] = v
    ids = full[:, 0].astype(np.int64)
    linenos = np.array([r[0] for r in atoms_rows], dtype=np.int64)
    for k in range(natoms):
        words = atoms_rows[k][1]
        if full[k, 0] != ids[k] or ids[k] < 1:
            _fail(path, linenos[k], f"atom id {words[0]!r} must be a positive integer")
        if full[k, 1] != int(full[k, 1]) or not 1 <= full[k, 1] <= max(ntypes, 1):
            _fail(path, linenos[k], f"atom type {words[1]} out of range: allowed 1..{ntypes}")
        if not full[k, 2] >= 0.0:
            _fail(path, linenos[k], f"diameter = {words[2]} must be >= 0")
    order = np.argsort(ids, kind="stable")
    sorted_ids = ids[order]
    dup = np.nonzero(np.diff(sorted_ids) == 0)[0]
    if dup.size:
        k = order[dup[0] + 1]
        _fail(path, linenos[k], f"duplicate atom id {ids[k]}")
    full = full[order]
    vel = np.zeros((natoms, 6))
    if vel_rows is not None:
        vvals = _parse_columns(path, vel_rows, (7,), "Velocities (sphere: id vx vy vz wx wy wz)")
        pos = {int(a): k for k, a in enumerate(sorted_ids)}
        seen = np.zeros(natoms, dtype=bool)
        for (lineno, words), v in zip(vel_rows, vvals):
            k = pos.get(int(v[0])) if v[0] == int(v[0]) else None
            if k is None:
                _fail(path, lineno, f"Velocities line names atom id {words[0]}, not in Atoms")
            if seen[k]:
                _fail(path, lineno, f"Velocities line repeats atom id {int(v[0])}")
            seen[k] = True
            vel[k] = v[1:]
    return LammpsData(
        ids=sorted_ids, type=full[:, 1].astype(np.int32), diameter=full[:, 2].copy(),
        density=full[:, 3].copy(), x=full[:, 4].copy(), y=full[:, 5].copy(),
        z=full[:, 6].copy(), vx=vel[:, 0].copy(), vy=vel[:, 1].copy(), vz=vel[:, 2].copy(),
        omega=vel[:, 5].copy(), box=(*box["x"], *box["y"], *box["z"]), n_types=ntypes,
        title=title, image=full[:, 7:10].astype(np.int32))


def write_lammps_data(path, data):
    """Write ``data`` (a :class:`LammpsData`) as an ``atom_style sphere`` data file.

    Whole or not at all (temporary file in the same directory + ``os.replace``).
    Numbers are written with 17 significant digits, so reading the file back
    gives the same float64 values.
    """
    path = os.fspath(path)
    n = data.n
    for name in ("type", "diameter", "density", "x", "y", "z", "vx", "vy", "vz", "omega"):
        arr = getattr(data, name)
        if len(arr) != n:
            raise ValueError(f"LammpsData.{name} has length {len(arr)}: must equal len(ids) = {n}")
    image = data.image if data.image is not None else np.zeros((n, 3), dtype=np.int32)
    xlo, xhi, ylo, yhi, zlo, zhi = data.box
    out = [data.title or "LAMMPS data file written by grainflow", "",
           f"{n} atoms", f"{data.n_types} atom types", "",
           f"{xlo!r} {xhi!r} xlo xhi", f"{ylo!r} {yhi!r} ylo yhi", f"{zlo!r} {zhi!r} zlo zhi",
           "", "Atoms # sphere", ""]
    g = "{:.17g}".format
    for k in range(n):
        out.append(f"{int(data.ids[k])} {int(data.type[k])} {g(data.diameter[k])} {g(data.density[k])} "
                   f"{g(data.x[k])} {g(data.y[k])} {g(data.z[k])} "
                   f"{int(image[k, 0])} {int(image[k, 1])} {int(image[k, 2])}")
    out += ["", "Velocities", ""]
    for k in range(n):
        out.append(f"{int(data.ids[k])} {g(data.vx[k])} {g(data.vy[k])} {g(data.vz[k])} 0 0 {g(data.omega[k])}")
    text = "\n".join(out) + "\n"
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=os.path.basename(path) + ".", suffix=".part", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def disc_density_3d(diameter):
    """LAMMPS's 3D density column for a grain of mass m = d^2.

    diameter: array or float (d).  rho_3D = m / (pi d^3 / 6) = 6 / (pi d), the
    value ``write_data`` prints for the project's discs (areal density 4/pi).
    """
    d = np.asarray(diameter, dtype=float)
    return 6.0 / (np.pi * d)

"""netCDF trajectory files in the AMBER convention, with DEM extras.

Layout (docs/interfaces.md section 2): dimensions ``frame`` (unlimited),
``atom`` (every grain, plate grains included), ``spatial = 3`` (z = 0),
``cell_spatial``, ``cell_angular``, ``label``, ``plate = 2`` (bottom, top) and
``contact`` (a CF contiguous ragged array: frame k owns contacts
``contact_start[k] : contact_start[k] + contact_count[k]``).

Two on-disk formats share that layout:

- ``"netcdf4"`` (default): HDF5-based netCDF-4, zlib-compressed and shuffled,
  ``contact`` unlimited.  xarray, OVITO, VMD and cpptraj read it.

Periodicity: ``cell_lengths = (Lx, 0, 0)``.  The AMBER convention gives a
non-periodic direction the length zero, so OVITO reads the cell as periodic in
x only and spans y and z by the grains' bounding box; the layer's height is the
per-frame ``layer_extent``.
- ``"amber"``: netCDF-3 64-bit offset, uncompressed, the exact AMBER
  convention, which MDAnalysis (scipy-based reader) requires; ``contact`` is a
  fixed dimension (netCDF-3 allows one unlimited dimension) and index
  variables are int32.  :func:`convert_trajectory` turns one into the other.

Crash safety: frames are buffered in memory and committed by
:meth:`TrajectoryWriter.flush`, which writes a complete new ``path + ".part"``
under a temporary name and renames it into place, so the ``.part`` file is a
valid netCDF file at every instant; :meth:`TrajectoryWriter.close` marks it
``complete = 1`` and renames it to ``path``.  A resumed writer keeps the first
``resume_frames`` committed frames of an existing ``.part`` file and drops the
rest, so a run resumed from an engine checkpoint rewrites exactly the frames
that followed it.
"""

import json
import os
from dataclasses import dataclass, field

import netCDF4
import numpy as np
import xarray as xr

#: optional groups of per-frame fields; coordinates and time are always written
FIELDS = ("velocities", "spin", "plates", "contacts")

#: MDAnalysis insists on AMBER units; the real unit is in ``grainflow_units``
_U_LEN = {"units": "angstrom", "grainflow_units": "d"}
_U_VEL = {"units": "angstrom/picosecond", "grainflow_units": "d/sqrt(d/g)"}
_U_FORCE = {"grainflow_units": "m g (m = mass of a grain of diameter d)"}

#: per-frame variables: name -> (dtype, dims, field group or None, attributes)
FRAME_VARS = {
    "time": ("f8", ("frame",), None,
             {"units": "picosecond", "grainflow_units": "sqrt(d/g)", "long_name": "simulated time"}),
    "step": ("index", ("frame",), None, {"long_name": "engine step count", "units": "1"}),
    "coordinates": ("f4", ("frame", "atom", "spatial"), None,
                    {**_U_LEN, "long_name": "grain centre (x periodic in [0, Lx); z = 0)"}),
    "velocities": ("f4", ("frame", "atom", "spatial"), "velocities",
                   {**_U_VEL, "long_name": "grain velocity (z = 0)"}),
    "spin": ("f4", ("frame", "atom"), "spin",
             {"units": "1/sqrt(d/g)", "grainflow_units": "1/sqrt(d/g)",
              "long_name": "angular velocity omega (counterclockwise positive)"}),
    "cell_lengths": ("f8", ("frame", "cell_spatial"), None,
                     {**_U_LEN, "long_name": "Lx (x periodic); 0 in y and z: not periodic (the AMBER "
                      "convention, which OVITO honours; the layer's height is layer_extent)"}),
    "layer_extent": ("f8", ("frame",), None,
                     {**_U_LEN, "long_name": "extent of all grains in y, plate grains included "
                      "(y is not periodic)"}),
    "cell_angles": ("f8", ("frame", "cell_angular"), None, {"units": "degree"}),
    "plate_x": ("f8", ("frame", "plate"), "plates",
                {**_U_LEN, "long_name": "plate x displacement (rigid body reference point)"}),
    "plate_y": ("f8", ("frame", "plate"), "plates", {**_U_LEN, "long_name": "plate height"}),
    "plate_vx": ("f8", ("frame", "plate"), "plates", {**_U_VEL, "long_name": "plate x velocity"}),
    "plate_vy": ("f8", ("frame", "plate"), "plates", {**_U_VEL, "long_name": "plate y velocity"}),
    "plate_fx": ("f8", ("frame", "plate"), "plates",
                 {**_U_FORCE, "units": "m g", "long_name": "x force on the plate from the grains"}),
    "plate_fy": ("f8", ("frame", "plate"), "plates",
                 {**_U_FORCE, "units": "m g", "long_name": "y force on the plate from the grains"}),
    "plate_fx_mean": ("f8", ("frame", "plate"), "plates",
                      {**_U_FORCE, "units": "m g", "long_name": "x force on the plate from the grains, "
                       "averaged over the steps since the previous frame"}),
    "plate_fy_mean": ("f8", ("frame", "plate"), "plates",
                      {**_U_FORCE, "units": "m g", "long_name": "y force on the plate from the grains, "
                       "averaged over the steps since the previous frame"}),
}

#: the per-plate variables of a frame, read from the Sample attributes of the same names
PLATE_NAMES = ("plate_x", "plate_y", "plate_vx", "plate_vy", "plate_fx", "plate_fy", "plate_fx_mean",
               "plate_fy_mean")

#: labels a scene may attach to every frame: name -> (dtype, dims, attributes)
LABELS = {
    "applied_fx": ("f8", ("frame", "plate"),
                   {**_U_FORCE, "units": "m g", "long_name": "external x force on each plate "
                    "(0 where the plate's x motion is fixed, free or velocity-controlled)"}),
    "applied_fy": ("f8", ("frame", "plate"),
                   {**_U_FORCE, "units": "m g", "long_name": "external y load on each plate, "
                    "signed along +y (top plate load P Lx appears as -P Lx)"}),
    "ramp_step": ("i4", ("frame",), {"units": "1", "long_name": "index of the ramp step, time order"}),
    "ramp_direction": ("i1", ("frame",), {"units": "1", "long_name": "+1 ramp up, -1 ramp down"}),
    "applied_delta": ("f8", ("frame",), {"units": "1", "long_name": "applied F / (P Lx)"}),
    "branch": ("i4", ("frame",), {"units": "1", "long_name": "index of the kick amplitude"}),
    "time_since_kick": ("f8", ("frame",), {"units": "sqrt(d/g)",
                                           "long_name": "time since the kick (negative before)"}),
    "phase": ("i1", ("frame",), {"units": "1", "long_name": "0 transient, 1 steady production window"}),
}

#: contact variables: name -> (dtype, sample field, attributes)
CONTACT_VARS = {
    "contact_i": ("i4", "ci", {"long_name": "atom index i of the pair (force on i from j)"}),
    "contact_j": ("i4", "cj", {"long_name": "atom index j of the pair"}),
    "contact_fn": ("f4", "fn", {**_U_FORCE, "units": "m g",
                                "long_name": "normal force on i from j along n = (r_i - r_j)/|r_i - r_j|"}),
    "contact_ft": ("f4", "ft", {**_U_FORCE, "units": "m g",
                                "long_name": "tangential force on i from j along t = (n_y, -n_x)"}),
    "contact_solid": ("i1", "solid", {"units": "1",
                                      "long_name": "1: stuck and older than engine.solid_age t_c (default 1.1)"}),
    "contact_stuck": ("i1", "stuck", {"units": "1", "long_name": "1: |k_t delta_t| < mu F_n"}),
    "contact_age": ("f4", "age", {"units": "sqrt(d/g)", "long_name": "time since the contact began"}),
}

FORMATS = {"netcdf4": "NETCDF4", "amber": "NETCDF3_64BIT_OFFSET"}
_INT32_MAX = np.iinfo(np.int32).max


class TrajectoryError(ValueError):
    """A trajectory file is missing pieces, truncated, incomplete or corrupt."""


def _index_dtype(fmt):
    """Integer type of ``step`` and ``contact_start``: netCDF-3 has no int64."""
    return "i4" if fmt == "amber" else "i8"


def _attr_value(value):
    """A global attribute value netCDF can store (dicts and lists as JSON)."""
    if isinstance(value, (dict, list, tuple)):
        return json.dumps(value, sort_keys=True)
    if isinstance(value, (bool, np.bool_)):
        return int(value)
    if value is None:
        return ""
    return value


@dataclass
class _Header:
    """What every frame shares: global attributes, per-atom arrays, layout."""
    attrs: dict
    radius: np.ndarray
    mass: np.ndarray
    body: np.ndarray
    fields: tuple
    labels: tuple
    extra_atom_vars: dict = field(default_factory=dict)

    @property
    def n_atoms(self):
        return len(self.radius)


def _check_layout(fields, labels):
    bad = [f for f in fields if f not in FIELDS]
    if bad:
        raise ValueError(f"fields = {bad} unknown: allowed {list(FIELDS)}")
    bad = [name for name in labels if name not in LABELS]
    if bad:
        raise ValueError(f"labels = {bad} unknown: allowed {list(LABELS)}")


def _frame_from_sample(sample, labels, names, n_atoms, radius, Lx):
    """One frame as a dict of numpy arrays (the on-disk dtypes)."""
    x = np.asarray(sample.x, dtype=np.float64)
    if x.shape != (n_atoms,):
        raise ValueError(f"sample.x has shape {x.shape}, trajectory has {n_atoms} atoms")
    y = np.asarray(sample.y, dtype=np.float64)
    coords = np.zeros((n_atoms, 3), np.float32)
    coords[:, 0] = x
    coords[:, 1] = y
    vel = np.zeros((n_atoms, 3), np.float32)
    vel[:, 0] = sample.vx
    vel[:, 1] = sample.vy
    extent = float(np.max(y + radius) - np.min(y - radius)) if n_atoms else 0.0
    frame = {
        "time": np.float64(sample.time),
        "step": int(sample.step),
        "coordinates": coords,
        "velocities": vel,
        "spin": np.asarray(sample.omega, dtype=np.float32),
        "cell_lengths": np.array([Lx, 0.0, 0.0]),  # a zero length: that direction is not periodic
        "layer_extent": np.float64(extent),
        "cell_angles": np.array([90.0, 90.0, 90.0]),
    }
    for name in PLATE_NAMES:
        frame[name] = np.asarray(getattr(sample, name), dtype=np.float64).reshape(2)
    missing = [n for n in names if n not in labels]
    extra = [n for n in labels if n not in names]
    if missing or extra:
        raise ValueError(f"labels {sorted(labels)} do not match the trajectory's labels "
                         f"{list(names)} (missing {missing}, unexpected {extra})")
    for name in names:
        dtype, dims, _ = LABELS[name]
        value = np.asarray(labels[name], dtype=dtype)
        frame[name] = value.reshape(2) if "plate" in dims else value.reshape(())
    ci = getattr(sample, "ci", None)
    frame["contacts"] = None if ci is None else {
        var: np.asarray(getattr(sample, src), dtype=dtype) for var, (dtype, src, _) in CONTACT_VARS.items()}
    return frame


class TrajectoryWriter:
    """Writes a trajectory to ``path + ".part"``, renamed to ``path`` by :meth:`close`.

    Args:
        path: final file name (``.nc``).
        state: the engine state (or anything with ``radius``, ``mass``, ``body``
            arrays of shape (N,) and ``Lx``), for the per-atom variables.
        attrs: global attributes (the scene, material, engine settings, seed,
            code hash, ``t_c``, ...); dicts and lists are stored as JSON text.
        fields: optional per-frame groups to write, a subset of :data:`FIELDS`.
        labels: names of the per-frame scene labels (keys of :data:`LABELS`)
            that every :meth:`append` must supply.
        format: ``"netcdf4"`` (compressed) or ``"amber"`` (netCDF-3 for MDAnalysis).
        resume_frames: None to start afresh (a stale ``.part`` is discarded), or
            the number of frames recorded with the checkpoint being resumed: the
            existing ``.part`` file keeps its first ``resume_frames`` frames.
    """

    def __init__(self, path, state, attrs, fields=FIELDS, labels=(), format="netcdf4",
                 resume_frames=None, complevel=4):
        if format not in FORMATS:
            raise ValueError(f"format = {format!r} unknown: allowed {list(FORMATS)}")
        fields, labels = tuple(fields), tuple(labels)
        _check_layout(fields, labels)
        self.path = os.fspath(path)
        self.part = self.path + ".part"
        self.format = format
        self.complevel = int(complevel)
        self.Lx = float(state.Lx)
        self.header = _Header(attrs=dict(attrs), radius=np.asarray(state.radius, np.float64).copy(),
                              mass=np.asarray(state.mass, np.float64).copy(),
                              body=np.asarray(state.body, np.int8).copy(),
                              fields=fields, labels=labels)
        self._buffer = []
        self._closed = False
        if resume_frames is None:
            for stale in (self.part, self.part + ".tmp"):
                if os.path.exists(stale):
                    os.remove(stale)
            self.n_committed, self.n_contacts = 0, 0
        else:
            self.n_committed = int(resume_frames)
            self.n_contacts = _committed_contacts(self.part, self.n_committed,
                                                  "contacts" in fields, self.header.n_atoms)

    @property
    def n_frames(self):
        """Frames written so far (committed and buffered)."""
        return self.n_committed + len(self._buffer)

    def set_attrs(self, **attrs):
        """Add or change global attributes (stored with the next flush)."""
        self.header.attrs.update(attrs)

    def append(self, sample, labels=None):
        """Buffer one frame from an engine ``Sample`` and its scene ``labels`` dict.

        With the ``contacts`` field the sample must carry contacts
        (``sample(contacts=True)``).
        """
        if self._closed:
            raise ValueError(f"{self.path}: trajectory writer is closed")
        frame = _frame_from_sample(sample, labels or {}, self.header.labels, self.header.n_atoms,
                                   self.header.radius, self.Lx)
        if "contacts" in self.header.fields and frame["contacts"] is None:
            raise ValueError(f"{self.path}: the trajectory records contacts but the sample has "
                             "none (take it with sample(contacts=True))")
        self._buffer.append(frame)

    def flush(self):
        """Commit the buffered frames: write a complete new ``.part`` file atomically."""
        self._commit(complete=False)
        return self.n_committed

    def close(self):
        """Commit everything, mark the file ``complete = 1`` and rename it to ``path``."""
        if self._closed:
            return
        self._commit(complete=True)
        os.replace(self.part, self.path)
        self._closed = True

    def _commit(self, complete):
        tmp = self.part + ".tmp"
        old = self.part if self.n_committed > 0 else None
        try:
            n_contacts = _write_file(tmp, self.header, old, self.n_committed, self.n_contacts,
                                     self._buffer, self.format, self.complevel, complete)
        except BaseException:
            if os.path.exists(tmp):
                os.remove(tmp)
            raise
        os.replace(tmp, self.part)
        self.n_committed += len(self._buffer)
        self.n_contacts = n_contacts
        self._buffer = []


def _committed_contacts(part, n_frames, has_contacts, n_atoms):
    """Contacts owned by the first ``n_frames`` frames of an existing ``.part`` file."""
    if n_frames == 0:
        return 0
    if not os.path.exists(part):
        raise TrajectoryError(f"{part}: cannot resume at frame {n_frames}: the partial file is missing")
    try:
        with netCDF4.Dataset(part, "r") as nc:
            have = len(nc.dimensions["frame"])
            if have < n_frames or len(nc.dimensions["atom"]) != n_atoms:
                raise TrajectoryError(
                    f"{part}: cannot resume at frame {n_frames}: the partial file has {have} "
                    f"frames of {len(nc.dimensions['atom'])} atoms (expected >= {n_frames} of {n_atoms})")
            if not has_contacts:
                return 0
            k = n_frames - 1
            return int(nc["contact_start"][k]) + int(nc["contact_count"][k])
    except (OSError, KeyError, IndexError) as err:
        raise TrajectoryError(f"{part}: cannot resume from this partial file: {err}") from err


def _create_variables(nc, header, fmt, complevel, n_contacts_total):
    """Dimensions and variables of an empty trajectory (no frames yet)."""
    N = header.n_atoms
    nc.createDimension("frame", None)
    nc.createDimension("atom", N)
    nc.createDimension("spatial", 3)
    nc.createDimension("cell_spatial", 3)
    nc.createDimension("cell_angular", 3)
    nc.createDimension("label", 5)
    nc.createDimension("plate", 2)
    contacts = "contacts" in header.fields
    if contacts:
        # netCDF-3 has one unlimited dimension, and a zero length means unlimited there
        nc.createDimension("contact", None if fmt == "netcdf4" else max(n_contacts_total, 1))
    comp = {"zlib": True, "complevel": complevel, "shuffle": True} if fmt == "netcdf4" else {}
    frames_per_chunk = int(max(1, min(64, 2 ** 16 // max(1, 3 * N))))

    def make(name, dtype, dims, attrs):
        if dtype == "index":
            dtype = _index_dtype(fmt)
        kw = dict(comp)
        if comp:
            kw["chunksizes"] = tuple(frames_per_chunk if d == "frame" else
                                     2 ** 16 if d == "contact" else len(nc.dimensions[d]) for d in dims)
        var = nc.createVariable(name, dtype, dims, **kw)
        var.setncatts(attrs)
        return var

    nc.createVariable("spatial", "S1", ("spatial",))[:] = np.array(list("xyz"), "S1")
    nc.createVariable("cell_spatial", "S1", ("cell_spatial",))[:] = np.array(list("abc"), "S1")
    ang = nc.createVariable("cell_angular", "S1", ("cell_angular", "label"))
    ang[:] = np.array([list(w.ljust(5)) for w in ("alpha", "beta", "gamma")], "S1")
    for name, (dtype, dims, group, attrs) in FRAME_VARS.items():
        if group is None or group in header.fields:
            make(name, dtype, dims, attrs)
    for name in header.labels:
        dtype, dims, attrs = LABELS[name]
        make(name, dtype, dims, attrs)
    nc.createVariable("radius", "f8", ("atom",)).setncatts({**_U_LEN, "long_name": "grain radius"})
    nc.createVariable("mass", "f8", ("atom",)).setncatts(
        {"units": "m", "grainflow_units": "mass of a grain of diameter d", "long_name": "grain mass (2R)^2"})
    nc.createVariable("body", "i1", ("atom",)).setncatts(
        {"units": "1", "long_name": "0 free grain, 1 bottom plate grain, 2 top plate grain"})
    if contacts:
        make("contact_count", "i4", ("frame",),
             {"units": "1", "sample_dimension": "contact", "long_name": "number of contacts in the frame"})
        make("contact_start", "index", ("frame",),
             {"units": "1", "long_name": "offset of the frame's first contact along `contact`"})
        for name, (dtype, _, attrs) in CONTACT_VARS.items():
            make(name, dtype, ("contact",), attrs)


def _global_attrs(header, complete):
    attrs = {
        "Conventions": "AMBER",
        "ConventionVersion": "1.0",
        "program": "grainflow",
        "programVersion": str(header.attrs.get("programVersion", "")),
        "title": "grainflow DEM trajectory",
        "units": "length d, mass d^2 (areal density 4/pi), time sqrt(d/g)",
        "featureType": "trajectory",
    }
    for key, value in header.attrs.items():
        if key in ("Conventions", "ConventionVersion", "complete"):
            continue
        attrs[key] = _attr_value(value)
    if not attrs["programVersion"]:
        from grainflow import __version__
        attrs["programVersion"] = __version__
    attrs["complete"] = 1 if complete else 0
    return attrs


def _copied(src, name, a, b):
    """Frames a:b of per-frame variable ``name`` of an open source file, in the current
    convention: files written before ``layer_extent`` kept the extent in cell_lengths[:, 1]
    (and 1 in z), which read as periodic; both become 0 (not periodic)."""
    if name == "layer_extent" and name not in src.variables:
        return src["cell_lengths"][a:b, 1]
    if name == "cell_lengths":
        cell = np.array(src[name][a:b], dtype=np.float64)
        cell[:, 1:] = 0.0
        return cell
    return src[name][a:b]


def _write_file(dst, header, old, n_old, n_old_contacts, frames, fmt, complevel, complete):
    """Write a whole trajectory to ``dst``: the first ``n_old`` frames of file
    ``old`` (and its first ``n_old_contacts`` contacts) followed by ``frames``.
    Returns the total number of contacts."""
    contacts = "contacts" in header.fields
    new_counts = np.array([len(f["contacts"]["contact_i"]) for f in frames] if contacts else [],
                          dtype=np.int64)
    total = n_old_contacts + int(new_counts.sum())
    n_frames = n_old + len(frames)
    if fmt == "amber" and (total > _INT32_MAX or any(f["step"] > _INT32_MAX for f in frames)):
        raise ValueError(f"{dst}: over 2^31 contacts or steps do not fit the netCDF-3 'amber' format; "
                         "use format='netcdf4'")
    with netCDF4.Dataset(dst, "w", format=FORMATS[fmt]) as nc:
        nc.set_fill_off()
        _create_variables(nc, header, fmt, complevel, total)
        nc.setncatts(_global_attrs(header, complete))
        nc["radius"][:] = header.radius
        nc["mass"][:] = header.mass
        nc["body"][:] = header.body
        per_frame = [v for v in nc.variables.values() if v.dimensions and v.dimensions[0] == "frame"]
        per_contact = [v for v in nc.variables.values() if v.dimensions == ("contact",)]
        if old is not None and n_old > 0:
            with netCDF4.Dataset(old, "r") as src:
                src.set_auto_maskandscale(False)
                step = 256
                for a in range(0, n_old, step):
                    b = min(n_old, a + step)
                    for var in per_frame:
                        var[a:b] = _copied(src, var.name, a, b)
                step = 2 ** 20
                for a in range(0, n_old_contacts, step):
                    b = min(n_old_contacts, a + step)
                    for var in per_contact:
                        var[a:b] = src[var.name][a:b]
        if frames:
            sl = slice(n_old, n_frames)
            for var in per_frame:
                if var.name in ("contact_count", "contact_start"):
                    continue
                var[sl] = np.stack([np.asarray(f[var.name]) for f in frames])
            if contacts:
                starts = n_old_contacts + np.concatenate([[0], np.cumsum(new_counts)[:-1]])
                nc["contact_count"][sl] = new_counts.astype(np.int32)
                nc["contact_start"][sl] = starts
                if total > n_old_contacts:
                    csl = slice(n_old_contacts, total)
                    for name in CONTACT_VARS:
                        nc[name][csl] = np.concatenate([f["contacts"][name] for f in frames])
    return total


# ----------------------------------------------------------------------------- reading


def ovito_2d(frame, data):
    """OVITO pipeline function: mark the simulation cell two-dimensional (the grains lie in
    z = 0; the file's cell is periodic in x only).  Use it as
    ``pipeline.modifiers.insert(0, ovito_2d)`` (docs/visualisation.md)."""
    data.cell_.is2D = True


REQUIRED = ("time", "coordinates", "radius", "mass", "body", "cell_lengths")


def open_trajectory(path, require_complete=True):
    """Open a trajectory lazily as an ``xarray.Dataset``, after checking it.

    Args:
        path: a ``.nc`` file written by :class:`TrajectoryWriter` (either format).
        require_complete: refuse files without ``complete = 1`` (default); False
            lets a ``.part`` file be inspected.
    Raises:
        FileNotFoundError: no such file (the message says if a ``.part`` exists).
        TrajectoryError: not netCDF, truncated, incomplete, or inconsistent
            (missing variables, ragged contact index out of range).
    Times stay floats in sqrt(d/g): time decoding is off, whatever ``units`` says.
    """
    path = os.fspath(path)
    if not os.path.exists(path):
        hint = " (an incomplete .part file exists: the run has not finished)" \
            if os.path.exists(path + ".part") else ""
        raise FileNotFoundError(f"trajectory {path} does not exist{hint}")
    try:
        ds = xr.open_dataset(path, engine="netcdf4", decode_times=False, decode_timedelta=False,
                             mask_and_scale=False)
    except Exception as err:  # netCDF/HDF5 raise OSError, RuntimeError, ValueError, ...
        raise TrajectoryError(f"trajectory {path} is not a readable netCDF file "
                              f"(truncated or corrupt): {err}") from err
    try:
        _check_dataset(ds, path, require_complete)
    except TrajectoryError:
        ds.close()
        raise
    except Exception as err:
        ds.close()
        raise TrajectoryError(f"trajectory {path} is truncated or corrupt: {err}") from err
    return ds


def _check_dataset(ds, path, require_complete):
    if "AMBER" not in str(ds.attrs.get("Conventions", "")) or ds.attrs.get("program") != "grainflow":
        raise TrajectoryError(f"trajectory {path} is not a grainflow AMBER trajectory "
                              f"(Conventions = {ds.attrs.get('Conventions')!r}, "
                              f"program = {ds.attrs.get('program')!r})")
    if require_complete and int(ds.attrs.get("complete", 0)) != 1:
        raise TrajectoryError(f"trajectory {path} is incomplete (attribute complete != 1)")
    missing = [v for v in REQUIRED if v not in ds.variables]
    if missing:
        raise TrajectoryError(f"trajectory {path} lacks the variables {missing}")
    nf, na = ds.sizes.get("frame", 0), ds.sizes.get("atom", 0)
    if ds["coordinates"].shape != (nf, na, 3) or ds["time"].shape != (nf,):
        raise TrajectoryError(f"trajectory {path}: coordinates {ds['coordinates'].shape} / time "
                              f"{ds['time'].shape} do not match frame = {nf}, atom = {na}")
    if nf:
        # reading the last record is what exposes a truncated file
        last = np.asarray(ds["coordinates"][nf - 1].values)
        if not np.all(np.isfinite(last)):
            raise TrajectoryError(f"trajectory {path}: last frame has non-finite coordinates")
    if "contact_count" in ds.variables:
        count = np.asarray(ds["contact_count"].values, np.int64)
        start = np.asarray(ds["contact_start"].values, np.int64)
        expect = np.concatenate([[0], np.cumsum(count)[:-1]]) if nf else count
        if count.shape != (nf,) or np.any(count < 0) or not np.array_equal(start, expect):
            raise TrajectoryError(f"trajectory {path}: contact_start/contact_count are not a "
                                  "contiguous ragged index")
        total = int(count.sum())
        if total > ds.sizes.get("contact", 0):
            raise TrajectoryError(f"trajectory {path}: frames own {total} contacts but the file "
                                  f"holds {ds.sizes.get('contact', 0)}")
        if total:
            np.asarray(ds["contact_fn"][total - 1].values)
            ij = np.asarray(ds["contact_j"][total - 1].values)
            if not 0 <= int(ij) < na:
                raise TrajectoryError(f"trajectory {path}: contact atom index {int(ij)} out of range")


def frame_contacts(ds, frame):
    """The contacts of one frame of an opened trajectory, as a Dataset on ``contact``."""
    start = int(ds["contact_start"][frame])
    count = int(ds["contact_count"][frame])
    names = [n for n in CONTACT_VARS if n in ds.variables]
    return ds[names].isel(contact=slice(start, start + count))


def iter_frames(path, chunk=64):
    """Yield consecutive blocks of at most ``chunk`` frames, loaded in memory.

    Each block is an ``xarray.Dataset`` with the block's frames and only its own
    contacts; ``contact_start`` is re-based to the block, and the attribute
    ``frame_offset`` gives the index of its first frame in the file.  Memory is
    bounded by one block.
    """
    chunk = int(chunk)
    if chunk < 1:
        raise ValueError(f"chunk = {chunk} out of range: allowed >= 1")
    ds = open_trajectory(path)
    try:
        nf = ds.sizes["frame"]
        has_contacts = "contact_start" in ds.variables
        if has_contacts:
            start = np.asarray(ds["contact_start"].values, np.int64)
            count = np.asarray(ds["contact_count"].values, np.int64)
        for a in range(0, nf, chunk):
            b = min(nf, a + chunk)
            block = ds.isel(frame=slice(a, b))
            if has_contacts:
                c0, c1 = int(start[a]), int(start[b - 1] + count[b - 1])
                block = block.isel(contact=slice(c0, c1))
            block = block.load()
            if has_contacts:
                block["contact_start"] = block["contact_start"] - c0
            block.attrs["frame_offset"] = a
            yield block
    finally:
        ds.close()


def read_header(path):
    """The header of an existing trajectory file (for conversion)."""
    with netCDF4.Dataset(path, "r") as nc:
        attrs = {k: nc.getncattr(k) for k in nc.ncattrs()}
        fields = tuple(f for f in FIELDS if (f == "plates" and "plate_x" in nc.variables)
                       or (f == "contacts" and "contact_i" in nc.variables)
                       or f in nc.variables)
        labels = tuple(n for n in LABELS if n in nc.variables)
        header = _Header(attrs=attrs, radius=nc["radius"][:].data.astype(np.float64),
                         mass=nc["mass"][:].data.astype(np.float64),
                         body=nc["body"][:].data.astype(np.int8), fields=fields, labels=labels)
        n_frames = len(nc.dimensions["frame"])
        n_contacts = 0
        if "contacts" in fields and n_frames:
            n_contacts = int(nc["contact_start"][n_frames - 1]) + int(nc["contact_count"][n_frames - 1])
    return header, n_frames, n_contacts


def convert_trajectory(src, dst, format="amber", complevel=4):
    """Rewrite trajectory ``src`` in another format (``"amber"`` for MDAnalysis),
    whole or not at all.  Returns ``dst``."""
    if format not in FORMATS:
        raise ValueError(f"format = {format!r} unknown: allowed {list(FORMATS)}")
    open_trajectory(src).close()
    header, n_frames, n_contacts = read_header(src)
    dst = os.fspath(dst)
    tmp = dst + ".tmp"
    try:
        _write_file(tmp, header, src, n_frames, n_contacts, [], format, complevel, complete=True)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    os.replace(tmp, dst)
    return dst

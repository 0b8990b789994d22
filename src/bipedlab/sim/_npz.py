"""A :class:`~bipedlab.sim.result.Result` to an .npz file and back (:meth:`Result.to_npz`,
:meth:`Result.from_npz`; D169).

The file holds :meth:`Result.arrays` (every time series, and the impact and event records as one
array a field), the joint map and the actuated joints, and ``meta``: one JSON text of the status,
the detail, the settings and the scalars. No pickle: a file from elsewhere is read as numbers and
text, never run as code.
"""

from __future__ import annotations

import json
import zipfile

import numpy as np

#: The series every file holds (:meth:`Result.arrays`' first keys) and the two index arrays.
SERIES = (
    "t", "theta", "dtheta", "tau", "reference", "reference_rate", "error", "internal", "stance", "step",
    "foot", "reaction",
)  # fmt: skip
INDICES = ("joint_map", "actuated")
#: An impact's fields by the array that holds them (one row an impact), in Impact's order.
IMPACT = (
    ("time", "impact_time"), ("step", "impact_step"), ("stance_before", "impact_stance_before"),
    ("foot", "impact_foot"), ("step_length", "impact_step_length"), ("step_height", "impact_step_height"),
    ("step_duration", "impact_duration"), ("timed", "impact_timed"), ("admissible", "impact_admissible"),
    ("margins", "impact_margins"), ("impulse", "impact_impulse"),
    ("trailing_foot_velocity", "impact_trailing_foot_velocity"), ("theta", "impact_theta"),
    ("dtheta_minus", "impact_dtheta_minus"), ("dtheta_plus", "impact_dtheta_plus"),
)  # fmt: skip
EVENT = (("time", "event_time"), ("kind", "event_kind"), ("step", "event_step"), ("value", "event_value"),
         ("end_time", "event_end_time"))  # fmt: skip
#: The meta entries :func:`read` needs besides the status (those an older bipedlab did not write).
META = ("detail", "internal_names", "total_mass", "gravity", "n_function_evaluations", "wall_time")


def write(result, path) -> None:
    """Write ``result`` to ``path`` (checked and its folder made by the caller)."""
    from .._version import __version__

    # Provenance: which bipedlab wrote it, and every setting of the run (its seed included).
    meta = {"status": result.status.name, "model": result.model_name, "bipedlab_version": __version__,
            "message": result.message, "settings": result.settings, "detail": result.detail,
            "internal_names": list(result.internal_names), "total_mass": result.total_mass,
            "gravity": result.gravity, "n_function_evaluations": result.n_function_evaluations,
            "wall_time": result.wall_time}  # fmt: skip
    indices = {k: np.asarray(getattr(result, k)) for k in INDICES if getattr(result, k) is not None}
    np.savez(path, **result.arrays(), **indices, meta=np.array(json.dumps(meta, default=_plain)))


def _plain(value):
    """JSON's form of a setting it does not hold: a numpy scalar as the Python number (or bool) it is
    (``steps=np.int64(3)`` came back the text ``'3'``, review17), anything else as its text."""
    if isinstance(value, np.generic):
        return value.item()
    return str(value)


def read(cls, path, model):
    """The ``cls`` (:class:`Result`) that :func:`write` wrote to ``path``; ``model`` as
    :meth:`Result.from_npz` takes it."""
    from .. import _validation as check
    from .result import Event, EventKind, Impact, Status

    if model is not None:
        # A catalogue name given for the plant sat in Result.model until a drawing read its joints
        # (review17); simulate's words (D169).
        check.model_like("model", model)
    arrays, meta = _load(path)
    missing = [k for k in (*SERIES, *INDICES) if k not in arrays]
    missing += [f"meta {k}" for k in META if k not in meta]
    for fields in (IMPACT, EVENT):
        if fields[0][1] in arrays:  # the records were written: each of their arrays is needed
            missing += [key for _, key in fields if key not in arrays]
    if missing:
        raise ValueError(
            f"Result.from_npz: {str(path)!r} lacks {', '.join(missing)} (written by bipedlab "
            f"{meta.get('bipedlab_version', '?')}, whose to_npz wrote less than Result.from_npz reads; "
            "np.load reads its arrays)"
        )
    try:
        status = Status[meta["status"]]
    except (KeyError, TypeError):
        raise ValueError(f"Result.from_npz: {str(path)!r} has status {meta.get('status')!r}, not a "
                         f"Status ({', '.join(s.name for s in Status)})") from None  # fmt: skip
    impacts = tuple(Impact(*row) for row in _records(arrays, IMPACT, {"step": int, "stance_before": int,
                                                                     "timed": bool, "admissible": bool}))
    kinds = EventKind._value2member_map_
    events = tuple(Event(*row) for row in _records(arrays, EVENT, {"kind": lambda k: kinds[int(k)],
                                                                  "step": int}))  # fmt: skip
    return cls(
        status=status, **{k: arrays[k] for k in SERIES}, internal_names=tuple(meta["internal_names"]),
        events=events, impacts=impacts, model_name=meta["model"], total_mass=float(meta["total_mass"]),
        gravity=float(meta["gravity"]), model=_model(meta["model"]) if model is None else model,
        joint_map=arrays["joint_map"], actuated=arrays["actuated"], settings=meta["settings"],
        n_function_evaluations=int(meta["n_function_evaluations"]), wall_time=float(meta["wall_time"]),
        detail=meta["detail"],
    )  # fmt: skip


def _load(path) -> tuple[dict, dict]:
    """Every array of the .npz at ``path`` and its meta (a dict), read without pickle; a file that is
    not an .npz of arrays is a ValueError naming it (numpy's words for one are of pickles)."""
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except FileNotFoundError:
        raise
    except (ValueError, OSError, zipfile.BadZipFile, AttributeError, TypeError) as err:
        # AttributeError/TypeError: a .npy file loads as an array, which is no context manager.
        raise ValueError(f"Result.from_npz: {str(path)!r} is not an .npz file of arrays ({err})") from None
    try:
        meta = json.loads(str(arrays.pop("meta")))
    except (KeyError, ValueError):
        meta = None
    if not isinstance(meta, dict):
        raise ValueError(f"Result.from_npz: {str(path)!r} holds no meta that Result.to_npz writes "
                         "(its status, settings and model name)")  # fmt: skip
    return arrays, meta


def _records(arrays: dict, fields: tuple, scalar: dict):
    """The rows of one record type (its fields' arrays, one row a record) as tuples of field values:
    a field of one number a row as ``scalar[name]`` makes it (float by default), the others as arrays."""
    first = fields[0][1]
    if first not in arrays:
        return
    columns = []
    for name, key in fields:
        a = arrays[key]
        if a.ndim == 1:
            make = scalar.get(name, float)
            columns.append([make(x) for x in a.tolist()])
        else:
            columns.append(list(a.copy()))  # each record's own rows of one private copy
    yield from zip(*columns, strict=True)


def _model(name):
    """The model ``bipedlab.models.get`` knows by ``name``, else None (a model of one's own, not
    registered in this process: the caller passes it)."""
    from .. import models

    return models.get(name) if models.known(name) else None

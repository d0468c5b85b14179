"""Demonstration files: KROCO HDF5, sequence HDF5 and CSV (docs/formats.md "Demonstrations").

Every reader returns demonstrations in the sample conventions of thesis Eq. 3.3;
:func:`read_demonstrations` picks the reader by the file's layout and is what the ``fof``
commands use. All writers are atomic (temporary file in the target directory, then
``os.replace``). Readers raise :class:`~.model.DemonstrationError` naming the file and the
path inside it.

Import-light on purpose (numpy only): h5py is imported when an HDF5 file is opened, the
skill library only when a sequence file is read with the default vocabulary.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Iterable, Mapping, Sequence
from enum import Enum
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal

import numpy as np

from ..constants import KROCO_WRENCH_SIGN, SAMPLE_COLUMNS, SAMPLE_RATE, SAMPLE_WIDTH
from ..files import InputFileError, atomic_write, input_problem, read_text
from .model import GRIPPER, Demonstration, DemonstrationError, Segment, segments_from_labels

KROCO_LABELS: tuple[str, ...] = (
    "touch",
    "press",
    "press_and_slide",
    "contour",
    "insert",
    "hand_over",
    "turn",
    "push",
)
"""KROCO class names by class id (0 … 7)."""

SEQUENCE_LABELS: tuple[str, ...] = (
    "move",
    "pick",
    "place",
    "open_gripper",
    "close_gripper",
    "press",
    "slide",
    "contour",
    "peg_in_hole",
    "user",
)
"""Per-sample vocabulary of whole-task sequence files."""

SEQUENCE_SKILLS: Mapping[str, str] = MappingProxyType(
    {
        "move": "move",
        "pick": "pick",
        "place": "place",
        "open_gripper": "open_gripper",
        "close_gripper": "close_gripper",
        "press": "press",
        "slide": "press_and_slide",
        "contour": "contour",
        "peg_in_hole": "insert",
        "user": "hand_over",
    }
)
"""Sequence label (:data:`SEQUENCE_LABELS`) → skill of the library
(``fof skills``), whose class becomes the recognized step's ``fof:skillType``.

Most labels are the skill's name. ``slide`` is the thesis' first name of *press and
slide* (Sec. 4.1.6 renamed it), ``peg_in_hole`` its other name of *insert* (Sec. 4.1.3),
and ``user`` the user interaction of a whole-task demonstration, a *hand-over* (an object
passed between robot and person, Sec. 4.1.3). The table is one-to-one, so the label is
read back from the skill type; ``fofsh:RecognizedSkillInstanceShape`` lists the same
skill classes.
"""


class _Default(Enum):
    """Sentinel for a ``vocabulary`` argument: the recording vocabulary."""

    RECORDING = "recording_labels()"


def recording_labels() -> tuple[str, ...]:
    """Default vocabulary when reading sequence files: :data:`SEQUENCE_LABELS` plus the
    names of the skill library (``SkillRegistry.default().names()``), whose skills the
    executor writes into recordings (``fof run --record``).

    Looked up on each call rather than at import: the skill library is discovered from
    the shipped skills, ``$FOF_SKILL_PATH`` and plug-ins (about a second), which reading a
    KROCO or CSV file, or starting the command line, must not pay for.
    """
    from ..skill import SkillRegistry

    return tuple(dict.fromkeys((*SEQUENCE_LABELS, *SkillRegistry.default().names())))


GripperConvention = Literal["kroco", "fof"]


# -- helpers -------------------------------------------------------------------------------


def _h5py():
    import h5py

    return h5py


def _open_h5(path: str | Path):
    problem = input_problem(path)
    if problem is not None:
        raise DemonstrationError(f"{path}: {problem}")
    h5py = _h5py()
    try:
        handle = h5py.File(path, "r")
    except FileNotFoundError:
        raise DemonstrationError(f"{path}: no such file") from None
    except OSError as exc:
        raise DemonstrationError(f"{path}: not a readable HDF5 file ({exc})") from None
    try:
        _check_links(handle, Path(path))
    except BaseException:
        handle.close()
        raise
    return handle


def _check_links(handle: Any, path: Path) -> None:
    """Refuse an HDF5 file whose links or datasets read other files outside the workspace.

    External links, external raw storage and virtual datasets make h5py open other files
    silently; a demonstration file from elsewhere could point them anywhere
    (:mod:`fof_framework.workspace`).
    """
    from ..workspace import WorkspaceError, check_reference

    h5py = _h5py()
    refused: list[str] = []  # raising inside h5py's visitor would corrupt its lock

    def check(target: str, what: str) -> None:
        try:
            check_reference(target, base=path.parent, what=what)
        except WorkspaceError as exc:
            refused.append(str(exc))

    def visit(name: str, link: Any) -> None:
        if isinstance(link, h5py.ExternalLink):
            check(link.filename, f"HDF5 external link /{name} →")
        elif isinstance(link, h5py.HardLink):
            node = handle[name]
            if isinstance(node, h5py.Dataset):
                for entry in node.external or ():
                    check(entry[0], f"HDF5 external storage of /{name} →")
                if node.is_virtual:
                    for source in node.virtual_sources():
                        if source.file_name != ".":
                            check(source.file_name, f"HDF5 virtual dataset /{name} →")

    handle.visititems_links(visit)
    if refused:
        raise DemonstrationError(f"{path}: {refused[0]}")


def _str(value: Any) -> str:
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, np.ndarray) and value.shape == ():
        return _str(value.item())
    return str(value)


def _matrix(path: str | Path, where: str, node: Any) -> np.ndarray:
    h5py = _h5py()
    if not isinstance(node, h5py.Dataset):
        raise DemonstrationError(
            f"{path}:{where}: expected an N × {SAMPLE_WIDTH} dataset, found a group"
        )
    if node.ndim != 2 or node.shape[1] != SAMPLE_WIDTH:
        raise DemonstrationError(
            f"{path}:{where}: dataset has shape {node.shape}, expected (N, {SAMPLE_WIDTH}) with "
            f"columns {', '.join(SAMPLE_COLUMNS)}"
        )
    return np.asarray(node[()], dtype=float)


def _check_sign(wrench_sign: int) -> None:
    if wrench_sign not in (1, -1):
        raise ValueError(f"wrench_sign must be +1 or -1, got {wrench_sign}")


def _convert(data: np.ndarray, gripper: GripperConvention, wrench_sign: int) -> np.ndarray:
    """Between file conventions and Eq. 3.3 (an involution: the same map both ways)."""
    if gripper not in ("kroco", "fof"):
        raise ValueError(f"gripper convention must be 'kroco' or 'fof', got {gripper!r}")
    _check_sign(wrench_sign)
    out = np.array(data, dtype=float)
    if wrench_sign == -1:
        out[:, 7:13] *= -1.0
    if gripper == "kroco":
        out[:, GRIPPER] = 1.0 - out[:, GRIPPER]
    return out


def _sort_keys(keys: Iterable[str]) -> list[str]:
    return sorted(keys, key=lambda k: (0, int(k), k) if k.isdigit() else (1, 0, k))


# -- KROCO -----------------------------------------------------------------------------------


def read_kroco(
    path: str | Path,
    *,
    gripper: GripperConvention = "kroco",
    wrench_sign: int = KROCO_WRENCH_SIGN,
    min_samples: int = 2,
    errors: list[tuple[str, str]] | None = None,
    index: int | None = None,
) -> list[Demonstration]:
    """Read a KROCO file: datasets ``data/<i>`` (N × 15) with attributes ``label`` (class
    id), ``label_string``, ``tool``, ``environment``, ``hash``; top-level ``labels``: the
    class-name table the ids index, or (as several tools write it) one integer class id
    per demonstration, named by :data:`KROCO_LABELS`.

    Args:
        gripper: the file's gripper column: ``"kroco"`` 0 open … 1 closed (KROCO's
            documented convention, the default), ``"fof"`` 0 closed … 1 open.
        wrench_sign: +1 if the file stores the wrench the tool exerts on the environment,
            −1 if it stores the opposite (see :data:`KROCO_WRENCH_SIGN`).
        errors: when a list is given, a demonstration that is invalid on its own (wrong
            width, NaN, too short, unknown class id, …) is skipped and ``(path inside the
            file, message)`` appended to it, so that one bad entry does not cost the rest;
            without it the first one raises.
        index: read only the ``index``-th demonstration (file order), leaving the others
            unchecked, so that a bad entry does not block looking at a good one.

    Returns demonstrations in Eq. 3.3 conventions, labelled with the class name.

    Raises:
        DemonstrationError: unreadable file, missing ``data`` group, wrong shapes, unknown
            class ids, or invalid samples.
    """
    _check_sign(wrench_sign)
    with _open_h5(path) as handle:
        if "data" not in handle or not isinstance(handle["data"], _h5py().Group):
            raise DemonstrationError(f"{path}: missing group /data (expected a KROCO file)")
        keys = _sort_keys(handle["data"].keys())
        names, ids = _kroco_label_table(path, handle, keys)
        position = {key: i for i, key in enumerate(keys)}
        demos = []
        for key in _chosen(path, keys, index):
            try:
                demo = _kroco_entry(path, handle, key, names, gripper, wrench_sign, min_samples)
                if ids is not None:
                    demo = _with_vector_label(path, key, demo, names, ids[position[key]])
            except DemonstrationError as error:
                if errors is None:
                    raise
                errors.append((f"/data/{key}", str(error)))
                continue
            demos.append(demo)
    return demos


def _kroco_label_table(
    path: str | Path, handle: Any, keys: list[str]
) -> tuple[tuple[str, ...], list[int] | None]:
    """The top-level ``labels`` of a KROCO file: ``(class names, per-demonstration ids)``.

    KROCO writes ``labels`` as the table of class names that the entries' ``label``
    attributes index. Several other tools write the class id of every demonstration
    there instead (integers, one per ``data/<i>`` entry in file order, names from
    :data:`KROCO_LABELS`). Both are read; anything else is an error naming the file.
    """
    if "labels" not in handle:
        return KROCO_LABELS, None
    node = handle["labels"]
    where = f"{path}:/labels"
    if not isinstance(node, _h5py().Dataset):
        raise DemonstrationError(f"{where}: expected a dataset of class names or class ids")
    raw = np.asarray(node[()]).reshape(-1)
    if raw.dtype.kind in "iu" or (
        raw.dtype.kind == "f" and raw.size and np.all(np.isfinite(raw)) and np.all(raw % 1 == 0)
    ):
        ids = [int(x) for x in raw]
        if len(ids) != len(keys):
            raise DemonstrationError(
                f"{where}: {len(ids)} class ids for {len(keys)} demonstrations in /data; "
                "expected one id per demonstration (or a table of class names)"
            )
        bad = sorted({i for i in ids if not 0 <= i < len(KROCO_LABELS)})
        if bad:
            raise DemonstrationError(
                f"{where}: class id(s) {', '.join(map(str, bad))}, expected 0 … "
                f"{len(KROCO_LABELS) - 1} ({', '.join(KROCO_LABELS)})"
            )
        return KROCO_LABELS, ids
    if raw.dtype.kind not in "OSU":
        raise DemonstrationError(
            f"{where}: {raw.dtype} values; expected class names (strings) or integer class "
            "ids, one per demonstration"
        )
    try:
        names = tuple(_str(x) for x in raw)
    except (UnicodeDecodeError, TypeError):
        raise DemonstrationError(f"{where}: class names are not UTF-8 text") from None
    if all(name.strip().lstrip("+-").isdigit() for name in names):
        raise DemonstrationError(
            f"{where}: holds numbers written as text ({', '.join(names[:5])}"
            f"{' …' if len(names) > 5 else ''}), not class names; write class ids as "
            "integers or class names as text"
        )
    if any(not name.strip() for name in names) or len(set(names)) != len(names):
        raise DemonstrationError(
            f"{where}: class names must be unique and not empty, got {list(names[:8])!r}"
        )
    return names, None


def _with_vector_label(
    path: str | Path, key: str, demo: Demonstration, names: tuple[str, ...], cls: int
) -> Demonstration:
    """The demonstration labelled from the file's per-demonstration id vector."""
    label = names[cls]
    if demo.label is not None and demo.label != label:
        raise DemonstrationError(
            f"{path}:/data/{key}: its label {demo.label!r} disagrees with /labels "
            f"(class id {cls}, {label!r})"
        )
    return demo.replace(label=label)


def _kroco_entry(
    path: str | Path,
    handle: Any,
    key: str,
    names: tuple[str, ...],
    gripper: GripperConvention,
    wrench_sign: int,
    min_samples: int,
) -> Demonstration:
    """One ``data/<key>`` entry of a KROCO file as a demonstration."""
    where = f"/data/{key}"
    node = handle["data"][key]
    if isinstance(node, _h5py().Group):
        if "data" not in node:
            raise DemonstrationError(f"{path}:{where}: missing dataset {where}/data")
        node, where = node["data"], f"{where}/data"
    raw = _matrix(path, where, node)
    attrs = dict(node.attrs)
    label = None
    if "label" in attrs:
        cls = int(np.asarray(attrs["label"]).reshape(-1)[0])
        if not 0 <= cls < len(names):
            raise DemonstrationError(
                f"{path}:{where}: class id {cls}, expected 0 … {len(names) - 1}"
            )
        label = names[cls]
    elif "label_string" in attrs:
        label = _str(attrs["label_string"])
    own = ("label", "tool", "environment", "fof_attributes", *_SEGMENT_ATTRS)
    extra = {
        k: (_str(v) if isinstance(v, bytes | str) else np.asarray(v).tolist())
        for k, v in attrs.items()
        if k not in own
    }
    try:
        if "fof_attributes" in attrs:
            extra = {**json.loads(_str(attrs["fof_attributes"])), **extra}
    except (ValueError, TypeError) as error:
        raise DemonstrationError(f"{path}:{where}: malformed fof metadata ({error})") from None
    segments = _read_segments(attrs, path, where)
    return Demonstration(
        _convert(raw, gripper, wrench_sign),
        sample_rate=SAMPLE_RATE,
        name=f"{path}:{where}",
        source=str(path),
        tool=_str(attrs["tool"]) if "tool" in attrs else None,
        environment=_str(attrs["environment"]) if "environment" in attrs else None,
        attributes=extra,
        label=label,
        segments=segments,
        min_samples=min_samples,
    )


_SEGMENT_ATTRS = ("segment_starts", "segment_ends", "segment_labels")


def _chosen(path: str | Path, keys: list[str], index: int | None) -> list[str]:
    """All ``keys``, or only the ``index``-th one."""
    if index is None:
        return keys
    if not 0 <= index < len(keys):
        raise DemonstrationError(
            f"{path}: demonstration index {index} out of range "
            + (f"0 … {len(keys) - 1}" if keys else "(the file holds none)")
        )
    return [keys[index]]


def _read_segments(attrs: Any, path: str | Path, where: str) -> list[Segment] | None:
    """The fof segment attributes of a dataset or group (``None`` when absent)."""
    if not all(k in attrs for k in _SEGMENT_ATTRS):
        return None
    try:
        starts = np.asarray(attrs["segment_starts"]).reshape(-1)
        ends = np.asarray(attrs["segment_ends"]).reshape(-1)
        names = json.loads(_str(attrs["segment_labels"]))
        return [
            Segment(int(a), int(b), str(c)) for a, b, c in zip(starts, ends, names, strict=True)
        ]
    except (ValueError, TypeError) as error:
        raise DemonstrationError(f"{path}:{where}: malformed fof segments ({error})") from None


def _write_segments(attrs: Any, segments: Sequence[Segment]) -> None:
    attrs["segment_starts"] = [seg.start for seg in segments]
    attrs["segment_ends"] = [seg.end for seg in segments]
    attrs["segment_labels"] = json.dumps([seg.label for seg in segments])


def write_kroco(
    path: str | Path,
    demos: Sequence[Demonstration],
    *,
    gripper: GripperConvention = "kroco",
    wrench_sign: int = KROCO_WRENCH_SIGN,
    labels: Sequence[str] = KROCO_LABELS,
) -> None:
    """Write demonstrations (each with a ``label`` in ``labels``) as a KROCO file.

    Demonstrations not at 50 Hz are resampled. ``gripper`` / ``wrench_sign`` as in
    :func:`read_kroco` (the conventions the file will use).

    Raises:
        DemonstrationError: a demonstration without a label from ``labels``.
    """
    _check_sign(wrench_sign)
    h5py = _h5py()
    prepared = []
    for i, demo in enumerate(demos):
        if demo.label not in labels:
            raise DemonstrationError(
                f"{demo.name or f'demonstration {i}'}: label {demo.label!r} is not a KROCO "
                f"class (expected one of {', '.join(labels)})"
            )
        prepared.append(demo.resample(SAMPLE_RATE))

    def write(tmp: str) -> None:
        with h5py.File(tmp, "w") as handle:
            handle.create_dataset(
                "labels", data=np.array(list(labels), dtype=object), dtype=h5py.string_dtype()
            )
            group = handle.create_group("data")
            for i, demo in enumerate(prepared):
                ds = group.create_dataset(str(i), data=_convert(demo.data, gripper, wrench_sign))
                ds.attrs["label"] = labels.index(demo.label)
                ds.attrs["label_string"] = demo.label
                ds.attrs["tool"] = demo.tool or ""
                ds.attrs["environment"] = demo.environment or ""
                ds.attrs["hash"] = str(demo.attributes.get("hash", ""))
                # fof extensions, ignored by KROCO readers: ground-truth segments and
                # the metadata attributes (JSON), so that nothing is lost in a round trip
                if demo.segments:
                    _write_segments(ds.attrs, demo.segments)
                ds.attrs["fof_attributes"] = json.dumps(dict(demo.attributes), default=_jsonable)

    atomic_write(path, write)


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return str(value)


# -- sequence files ------------------------------------------------------------------------


def _check_vocabulary(
    labels: Sequence[str | None], vocabulary: Iterable[str] | None, what: str
) -> None:
    if vocabulary is None:
        return
    allowed = set(vocabulary)
    for i, label in enumerate(labels):
        if label not in allowed:
            raise DemonstrationError(
                f"{what}: label {label!r} at sample {i} is not in the vocabulary "
                f"(expected one of {', '.join(sorted(allowed))})"
            )


def read_sequence(
    path: str | Path,
    *,
    vocabulary: Iterable[str] | Literal[_Default.RECORDING] | None = _Default.RECORDING,
    min_samples: int = 2,
    errors: list[tuple[str, str]] | None = None,
    index: int | None = None,
) -> list[Demonstration]:
    """Read a sequence file (``demos/<k>/data`` N × 15, ``demos/<k>/labels`` N strings,
    attribute ``task``; file attribute ``sample_rate``), e.g. one from ``fof run --record``.

    Args:
        vocabulary: allowed labels (default :func:`recording_labels`); ``None``: any.
        errors: as in :func:`read_kroco`: skip a demonstration that is invalid on its own
            and append ``(path inside the file, message)``; without it the first raises.
        index: as in :func:`read_kroco`: only the ``index``-th demonstration.

    Raises:
        DemonstrationError: missing groups or datasets, wrong shapes, labels not matching
            the samples or outside the vocabulary, invalid samples.
    """
    vocab: tuple[str, ...] | None
    if vocabulary is _Default.RECORDING:
        vocab = recording_labels()
    else:
        vocab = None if vocabulary is None else tuple(vocabulary)
    with _open_h5(path) as handle:
        if "demos" not in handle or not isinstance(handle["demos"], _h5py().Group):
            raise DemonstrationError(f"{path}: missing group /demos (expected a sequence file)")
        rate = float(np.asarray(handle.attrs.get("sample_rate", SAMPLE_RATE)))
        demos = []
        for key in _chosen(path, _sort_keys(handle["demos"].keys()), index):
            try:
                demo = _sequence_entry(path, handle, key, rate, vocab, min_samples)
            except DemonstrationError as error:
                if errors is None:
                    raise
                errors.append((f"/demos/{key}", str(error)))
                continue
            demos.append(demo)
    return demos


def _sequence_entry(
    path: str | Path,
    handle: Any,
    key: str,
    rate: float,
    vocab: tuple[str, ...] | None,
    min_samples: int,
) -> Demonstration:
    """One ``demos/<key>`` group of a sequence file as a demonstration."""
    where = f"/demos/{key}"
    group = handle["demos"][key]
    if not isinstance(group, _h5py().Group):
        raise DemonstrationError(f"{path}:{where}: expected a group, found a dataset")
    if "data" not in group:
        raise DemonstrationError(f"{path}:{where}: missing dataset {where}/data")
    data = _matrix(path, f"{where}/data", group["data"])
    labels = None
    if "labels" in group:
        raw = np.asarray(group["labels"][()]).reshape(-1)
        labels = [_str(x) for x in raw]
        if len(labels) != len(data):
            raise DemonstrationError(
                f"{path}:{where}/labels: {len(labels)} labels for {len(data)} samples "
                "(expected one per sample)"
            )
        _check_vocabulary(labels, vocab, f"{path}:{where}/labels")
    task = _str(group.attrs["task"]) if "task" in group.attrs else None
    attributes = {"task": task} if task is not None else {}
    return Demonstration(
        data,
        sample_rate=rate,
        name=f"{path}:{where}",
        source=str(path),
        attributes=attributes,
        labels=labels,
        segments=_read_segments(group.attrs, path, where),
        min_samples=min_samples,
    )


def write_sequence(
    path: str | Path,
    demos: Sequence[Demonstration],
    *,
    vocabulary: Iterable[str] | None = SEQUENCE_LABELS,
    tasks: Sequence[str] | None = None,
) -> None:
    """Write demonstrations as ``demos/0`` … of a sequence file at 50 Hz (atomically).

    Every sample needs a label (:attr:`Demonstration.labels`) from ``vocabulary``
    (``None``: any). The ``task`` attribute is ``tasks[k]``, else the demonstration's
    ``attributes["task"]``, else its name, else ``""``.

    Raises:
        DemonstrationError: unlabelled samples or labels outside the vocabulary.
    """
    h5py = _h5py()
    vocab = None if vocabulary is None else tuple(vocabulary)
    prepared = []
    for k, demo in enumerate(demos):
        demo = demo.resample(SAMPLE_RATE)
        what = demo.name or f"demonstration {k}"
        labels = demo.labels
        if labels is None or any(x is None for x in labels):
            raise DemonstrationError(f"{what}: sequence files need a label for every sample")
        _check_vocabulary(labels, vocab, what)
        task = tasks[k] if tasks is not None else str(demo.attributes.get("task", demo.name or ""))
        # Segments are stored only where the labels alone would lose a boundary (two
        # consecutive steps of the same skill).
        explicit = demo.segments != segments_from_labels(labels)
        prepared.append((demo.data, labels, task, demo.segments if explicit else None))

    def write(tmp: str) -> None:
        with h5py.File(tmp, "w") as handle:
            handle.attrs["sample_rate"] = SAMPLE_RATE
            for k, (data, labels, task, segments) in enumerate(prepared):
                group = handle.create_group(f"demos/{k}")
                group.attrs["task"] = task
                if segments is not None:
                    _write_segments(group.attrs, segments)
                group.create_dataset("data", data=data)
                group.create_dataset(
                    "labels", data=np.array(list(labels), dtype=object), dtype=h5py.string_dtype()
                )

    atomic_write(path, write)


# -- CSV -----------------------------------------------------------------------------------


def read_csv(path: str | Path, *, rate: float = SAMPLE_RATE, min_samples: int = 2) -> Demonstration:
    """Read a CSV with header ``p_x, …, h`` (:data:`~.model.COLUMNS`) and optional ``t``
    (s; the samples are resampled to ``rate``) and ``label`` (per-sample) columns.

    Without ``t`` the rows are taken to be at ``rate`` Hz. Empty labels are unlabelled.

    Raises:
        DemonstrationError: missing file or columns, unknown columns, non-numeric cells,
            invalid samples or timestamps.
    """
    try:
        text = read_text(path, what="CSV file")
    except InputFileError as exc:
        raise DemonstrationError(str(exc)) from None
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        raise DemonstrationError(
            f"{path}: empty file, expected a header row {','.join(SAMPLE_COLUMNS)}"
        )
    header = [h.strip() for h in rows[0]]
    missing = [c for c in SAMPLE_COLUMNS if c not in header]
    if missing:
        raise DemonstrationError(
            f"{path}: header lacks column(s) {', '.join(missing)}; expected "
            f"{','.join(SAMPLE_COLUMNS)} plus optional t and label"
        )
    unknown = [c for c in header if c not in (*SAMPLE_COLUMNS, "t", "label")]
    if unknown or len(set(header)) != len(header):
        raise DemonstrationError(
            f"{path}: unexpected or duplicate column(s) {', '.join(unknown) or header}"
        )
    index = {c: i for i, c in enumerate(header)}
    numeric = [*SAMPLE_COLUMNS, *(["t"] if "t" in index else [])]
    values = np.empty((len(rows) - 1, len(numeric)))
    labels: list[str | None] = []
    for r, row in enumerate(rows[1:]):
        if len(row) != len(header):
            raise DemonstrationError(
                f"{path}: line {r + 2} has {len(row)} cells, expected {len(header)}"
            )
        for c, name in enumerate(numeric):
            try:
                values[r, c] = float(row[index[name]])
            except ValueError:
                raise DemonstrationError(
                    f"{path}: line {r + 2} column {name}: {row[index[name]]!r} is not a number"
                ) from None
        if "label" in index:
            labels.append(row[index["label"]].strip() or None)
    kwargs: dict[str, Any] = {
        "name": str(path),
        "source": str(path),
        "labels": labels if "label" in index else None,
        "min_samples": min_samples,
    }
    if "t" in index:
        return Demonstration.from_timestamps(
            values[:, :SAMPLE_WIDTH], values[:, SAMPLE_WIDTH], rate=rate, **kwargs
        )
    return Demonstration(values, sample_rate=rate, **kwargs)


def write_csv(path: str | Path, demo: Demonstration, *, times: bool = True) -> None:
    """Write one demonstration as CSV (header; ``t`` first if ``times``; ``label`` last
    when the demonstration has ground truth), atomically."""
    labels = demo.labels
    header = [
        *(["t"] if times else []),
        *SAMPLE_COLUMNS,
        *(["label"] if labels is not None else []),
    ]

    def write(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(header)
            for i, row in enumerate(demo.data):
                cells = [repr(float(t)) for t in ([demo.times[i]] if times else [])]
                cells += [repr(float(x)) for x in row]
                if labels is not None:
                    cells.append(labels[i] or "")
                writer.writerow(cells)

    atomic_write(path, write)


# -- detection -----------------------------------------------------------------------------


def detect_format(path: str | Path) -> Literal["csv", "kroco", "sequence"]:
    """``"csv"`` by suffix, else ``"sequence"`` (``/demos``) or ``"kroco"`` (``/data``).

    Raises:
        DemonstrationError: missing file or an HDF5 file with neither layout.
    """
    if Path(path).suffix.lower() == ".csv":
        return "csv"
    with _open_h5(path) as handle:
        if "demos" in handle:
            return "sequence"
        if "data" in handle:
            return "kroco"
    raise DemonstrationError(f"{path}: neither a sequence file (/demos) nor a KROCO file (/data)")


def read_demonstrations(
    path: str | Path,
    *,
    gripper: GripperConvention = "kroco",
    wrench_sign: int = KROCO_WRENCH_SIGN,
    vocabulary: Iterable[str] | Literal[_Default.RECORDING] | None = _Default.RECORDING,
    errors: list[tuple[str, str]] | None = None,
    index: int | None = None,
) -> list[Demonstration]:
    """All demonstrations of a KROCO, sequence or CSV file, by its layout (:func:`detect_format`).

    The one reader of demonstration files behind every ``fof`` command (``fof demo``,
    ``train``, ``evaluate``, ``recognize``, …), so that all of them see the same samples in
    the conventions of thesis Eq. 3.3.

    Args:
        gripper, wrench_sign: the conventions of a KROCO file (see :func:`read_kroco`;
            defaults: KROCO's gripper convention and :data:`KROCO_WRENCH_SIGN`).
        vocabulary: allowed labels of a sequence file (default :func:`recording_labels`,
            looked up only when a sequence file is read); ``None``: any.
        errors: KROCO and sequence files: skip a demonstration that is invalid on its own
            and append ``(path inside the file, message)`` (see :func:`read_kroco`).
        index: read only the ``index``-th demonstration (a CSV file holds one, index 0).

    Raises:
        DemonstrationError: missing or malformed file, or (without ``errors``) an invalid
            demonstration in it.
        ValueError: an unknown ``gripper`` convention or a ``wrench_sign`` other than ±1.
    """
    _check_sign(wrench_sign)
    if gripper not in ("kroco", "fof"):
        raise ValueError(f"gripper convention must be 'kroco' or 'fof', got {gripper!r}")
    kind = detect_format(path)
    if kind == "csv":
        _chosen(path, ["0"], index)
        return [read_csv(path)]
    if kind == "sequence":
        return read_sequence(path, vocabulary=vocabulary, errors=errors, index=index)
    return read_kroco(path, gripper=gripper, wrench_sign=wrench_sign, errors=errors, index=index)


__all__ = [
    "KROCO_LABELS",
    "SEQUENCE_LABELS",
    "SEQUENCE_SKILLS",
    "detect_format",
    "read_csv",
    "read_demonstrations",
    "read_kroco",
    "read_sequence",
    "recording_labels",
    "write_csv",
    "write_kroco",
    "write_sequence",
]

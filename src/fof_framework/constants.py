"""Constants shared across packages, each defined here and only here.

The recorded robot state is the demonstration sample of thesis Eq. 3.3, the same for
kinesthetic teaching, for the simulated teacher and for ``fof run --record``; the contact
thresholds are those of thesis 4.2.2; the control and physics rates are the ones the
executor and the teaching simulator run at. Every other module imports these names from
here rather than repeating a number.
"""

from __future__ import annotations

SAMPLE_RATE = 50.0
"""Demonstration sample rate, Hz (thesis 3.1: 1 kHz recording down-sampled to 50 Hz)."""

SAMPLE_COLUMNS: tuple[str, ...] = (
    "p_x",
    "p_y",
    "p_z",
    "q_x",
    "q_y",
    "q_z",
    "q_w",
    "f_x",
    "f_y",
    "f_z",
    "tau_x",
    "tau_y",
    "tau_z",
    "g",
    "h",
)
"""The 15 columns of a sample ``[p(3), q xyzw(4), f(3), τ(3), g, h]`` (thesis Eq. 3.3);
also the CSV header (``tau`` spells τ)."""

SAMPLE_WIDTH = len(SAMPLE_COLUMNS)
"""Number of columns of a sample (15)."""

FORCE_THRESHOLD = 5.0
"""δ_f of thesis 4.2.2: a sample with ‖f‖ above this is in contact, N."""

TORQUE_THRESHOLD = 2.0
"""δ_ρ of thesis 4.2.2: a sample with ‖τ‖ above this is in contact, Nm."""

KROCO_WRENCH_SIGN = 1
"""Default ``wrench_sign`` for KROCO files: +1, the file stores the wrench the tool exerts
on the environment (thesis Eq. 3.3, which the thesis uses for all its data including
KROCO). The KROCO description does not state the sign; pass -1 for files that store the
sensed wrench (environment on tool)."""

NO_OBJECT, MOVING, HOLDING = -1, 0, 1
"""Grasp status values h of thesis Eq. 3.3: no object, fingers moving, object held."""

EXECUTION_TIME_STEP = 1.0 / 240.0
"""Physics step and control period of task execution, s (pybullet's default rate).
Executing planned motions, grasps and the contact skills is stable at 240 Hz and runs
more than 10× faster than real time (benchmarks/bench_execution.py)."""

TEACHING_TIME_STEP = 1e-3
"""Physics step of the teaching simulator, s (1 kHz; the wrench of a 50 Hz sample is the
mean of 20 sub-steps, the sensor's anti-alias filter)."""

TEACHING_CONTROL_PERIOD = 1.0 / SAMPLE_RATE
"""Control and recording period of the teaching simulator, s (one sample per period)."""

DATASET_TIME_STEP = 2e-3
"""Physics step of ``fof dataset build``, s (500 Hz: the 50 Hz samples average 10
sub-steps; on the 8 teaching scripts it gives the same force peaks as 1 kHz to a few per
cent at 0.6× the cost, docs/teaching.md)."""

MAX_TEXT_INPUT_BYTES = 256 * 1024 * 1024
"""Largest text input (RDF, YAML task, SPARQL file) read by default, bytes (256 MiB).

A workcell of many thousands of artifacts is a few MB; a bigger file is almost surely
a mistake (a wrong path, a disk image) that would fill the memory before the parser
fails. ``FOF_MAX_INPUT_MB`` raises or lowers the bound."""

PROGRESS_DELAY = 1.0
"""Seconds a command works silently before it shows a spinner with what it is doing on
stderr (``fof validate`` of a long task or a big workcell); shorter work shows nothing."""

CORRECTION_WEIGHT = 3.0
"""Weight of a sample the person labelled (long-term memory) against a base-data sample
when retraining (thesis 4.2.5 leaves it open). With equal weights a corrected new way of
doing a skill moved the boundary only after 3-5 corrections; 3 makes one or two count
(measured with ``fof cv --group-by family --corrections``, docs/recognition.md)."""
UNSURE_MARGIN = 0.2
"""Reject option of skill recognition: when the Platt-scaled probability of the second
skill is within this much of the first one's, ``fof recognize`` says "unsure: A or B" and
asks instead of suggesting (thesis 4.2.5 lets the person correct a suggestion; the thesis
sets no threshold: 0.2 is this project's choice, ``--unsure-margin`` changes it)."""

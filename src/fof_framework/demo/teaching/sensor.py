"""The wrist force/torque sensor of a teaching setup, with what real setups vary (issue 11).

The simulator measures the wrench exactly (averaged over the physics sub-steps). A real
recording differs from lab to lab and day to day in ways that have nothing to do with the
skill, and a recogniser must not learn them. :class:`SensorSetup` is drawn once per
demonstration and applied to the recorded samples (:meth:`SensorSetup.apply`):

* **noise**: white Gaussian noise on force and torque (σ_f, σ_τ);
* **bias** left after taring, and an untared sensor now and then: a constant offset in
  the *sensor* frame, so that it turns with the hand in world axes;
* **bias drift**: a linear change of that offset over the demonstration (thermal drift,
  or the slowly wandering external-wrench estimate of a torque-sensing arm);
* **payload-identification error**: the held tool's mass and centre of mass known only
  approximately, so the compensation leaves ``δm g`` (world −z) and its moment about the
  sensor, which change with the hand's orientation; a tared sensor reads zero at the
  first sample's orientation;
* **filtering**: a causal 2nd-order Butterworth low-pass on the wrench at a random cut-off
  (many sensors and drivers filter; the thesis does not say how KROCO's were) — or none;
* **sample-time jitter**: the 50 Hz samples taken at slightly irregular instants but
  stored as if uniform (every column is re-interpolated at the jittered instants).

The magnitudes (module constants) keep the errors well below the 5 N / 2 Nm contact
thresholds, as on a working setup; :attr:`SensorSetup.attributes` records the draw in the
demonstration's attributes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ...constants import SAMPLE_RATE
from ...geometry import matrix_from_quaternion
from ...sim.world import GRAVITY
from ..model import FORCE, GRASP, QUATERNION, TORQUE

__all__ = [
    "BIAS_SIGMA",
    "CUTOFF_RANGE",
    "DRIFT_RATE_SIGMA",
    "FILTERED_PROBABILITY",
    "JITTER_RANGE",
    "PAYLOAD_COM_RANGE",
    "PAYLOAD_MASS_ERROR_SIGMA",
    "TARED_PROBABILITY",
    "SensorSetup",
]

TARED_PROBABILITY = 0.75
"""Share of demonstrations recorded right after the sensor was tared."""
BIAS_SIGMA = ((0.1, 0.01), (0.6, 0.06))
"""σ of the per-axis offset (N, Nm) for a tared and an untared sensor."""
DRIFT_RATE_SIGMA = (0.03, 0.003)
"""σ of the per-axis offset drift (N/s, Nm/s)."""
PAYLOAD_MASS_ERROR_SIGMA = 0.03
"""σ of the payload mass error, kg (clipped to ±3σ)."""
PAYLOAD_COM_RANGE = (0.02, 0.12)
"""Distance of the payload's centre of mass from the sensor along the tool axis, m."""
FILTERED_PROBABILITY = 0.6
"""Share of demonstrations whose wrench is low-pass filtered."""
CUTOFF_RANGE = (4.0, 20.0)
"""Cut-off frequency range of that filter, Hz (Nyquist is 25 Hz at 50 Hz)."""
JITTER_RANGE = (0.0, 0.003)
"""Range of the σ of the sample-time jitter, s."""


def _rotations(quaternions: NDArray) -> NDArray:
    """(n, 3, 3) rotation matrices of (n, 4) xyzw quaternions."""
    return np.stack([matrix_from_quaternion(q) for q in quaternions])


@dataclass(frozen=True)
class SensorSetup:
    """One draw of a sensor setup; :meth:`apply` turns exact wrenches into recorded ones.

    Attributes:
        force_sigma, torque_sigma: white-noise σ, N and Nm.
        force_bias, torque_bias: (3,) offset in the sensor frame at the first sample.
        force_drift, torque_drift: (3,) change of that offset per second.
        payload_mass_error: true minus identified payload mass, kg.
        payload_com: (3,) the payload's centre of mass in the sensor frame, m.
        tared: whether the reading at the first sample's orientation was zeroed.
        cutoff_hz: low-pass cut-off, Hz (``None``: unfiltered).
        jitter_s: σ of the sample-time jitter, s.
    """

    force_sigma: float = 0.2
    torque_sigma: float = 0.02
    force_bias: NDArray = field(default_factory=lambda: np.zeros(3))
    torque_bias: NDArray = field(default_factory=lambda: np.zeros(3))
    force_drift: NDArray = field(default_factory=lambda: np.zeros(3))
    torque_drift: NDArray = field(default_factory=lambda: np.zeros(3))
    payload_mass_error: float = 0.0
    payload_com: NDArray = field(default_factory=lambda: np.zeros(3))
    tared: bool = True
    cutoff_hz: float | None = None
    jitter_s: float = 0.0

    @classmethod
    def noise_only(cls, force_sigma: float, torque_sigma: float) -> SensorSetup:
        """An ideal sensor but for white noise (the setup before issue 11)."""
        return cls(force_sigma=float(force_sigma), torque_sigma=float(torque_sigma))

    @classmethod
    def draw(
        cls, rng: np.random.Generator, *, force_sigma: float, torque_sigma: float
    ) -> SensorSetup:
        """A random setup with the given noise (the other magnitudes: module constants)."""
        tared = bool(rng.random() < TARED_PROBABILITY)
        bias_f, bias_t = BIAS_SIGMA[0] if tared else BIAS_SIGMA[1]
        mass = float(np.clip(rng.normal(0.0, PAYLOAD_MASS_ERROR_SIGMA), -0.09, 0.09))
        com = np.array(
            [*rng.normal(0.0, 0.005, size=2), rng.uniform(*PAYLOAD_COM_RANGE)], dtype=float
        )
        filtered = bool(rng.random() < FILTERED_PROBABILITY)
        cutoff = float(rng.uniform(*CUTOFF_RANGE)) if filtered else None
        return cls(
            force_sigma=float(force_sigma),
            torque_sigma=float(torque_sigma),
            force_bias=rng.normal(0.0, bias_f, size=3),
            torque_bias=rng.normal(0.0, bias_t, size=3),
            force_drift=rng.normal(0.0, DRIFT_RATE_SIGMA[0], size=3),
            torque_drift=rng.normal(0.0, DRIFT_RATE_SIGMA[1], size=3),
            payload_mass_error=mass,
            payload_com=com,
            tared=tared,
            cutoff_hz=cutoff,
            jitter_s=float(rng.uniform(*JITTER_RANGE)),
        )

    @property
    def attributes(self) -> dict[str, float]:
        """The draw, for a demonstration's attributes (``sensor_*``; cut-off 0: unfiltered)."""
        return {
            "sensor_force_sigma": self.force_sigma,
            "sensor_torque_sigma": self.torque_sigma,
            "sensor_force_bias": float(np.linalg.norm(self.force_bias)),
            "sensor_force_drift": float(np.linalg.norm(self.force_drift)),
            "sensor_payload_mass_error": self.payload_mass_error,
            "sensor_tared": float(self.tared),
            "sensor_cutoff_hz": 0.0 if self.cutoff_hz is None else self.cutoff_hz,
            "sensor_jitter_s": self.jitter_s,
        }

    def apply(
        self, data: NDArray, rng: np.random.Generator, *, sample_rate: float = SAMPLE_RATE
    ) -> NDArray:
        """The (n, 15) samples as this sensor records them (a new array).

        The exact wrench plus the offset (bias + drift, sensor frame) and the payload
        error, filtered, plus white noise; then every column re-sampled at the jittered
        sample instants.
        """
        out = np.array(data, dtype=float, copy=True)
        n = len(out)
        if n == 0:
            return out
        t = np.arange(n) / sample_rate
        rot = _rotations(out[:, QUATERNION])
        offset_f = self.force_bias + t[:, None] * self.force_drift
        offset_t = self.torque_bias + t[:, None] * self.torque_drift
        error_f = np.einsum("nij,nj->ni", rot, offset_f)
        error_t = np.einsum("nij,nj->ni", rot, offset_t)
        if self.payload_mass_error != 0.0:
            weight = np.array([0.0, 0.0, self.payload_mass_error * GRAVITY])  # world z, GRAVITY < 0
            lever = np.einsum("nij,j->ni", rot, self.payload_com)
            payload_f = np.broadcast_to(weight, (n, 3))
            payload_t = np.cross(lever, weight)
            if self.tared:  # zeroed at the first orientation
                payload_f = payload_f - payload_f[0]
                payload_t = payload_t - payload_t[0]
            error_f = error_f + payload_f
            error_t = error_t + payload_t
        out[:, FORCE] += error_f
        out[:, TORQUE] += error_t
        if self.cutoff_hz is not None:
            out[:, FORCE.start : TORQUE.stop] = _low_pass(
                out[:, FORCE.start : TORQUE.stop], self.cutoff_hz, sample_rate
            )
        out[:, FORCE] += rng.normal(0.0, self.force_sigma, size=(n, 3))
        out[:, TORQUE] += rng.normal(0.0, self.torque_sigma, size=(n, 3))
        if self.jitter_s > 0.0 and n > 1:
            out = _resample_at(out, rng.normal(0.0, self.jitter_s * sample_rate, size=n))
        return out


def _low_pass(x: NDArray, cutoff_hz: float, sample_rate: float) -> NDArray:
    """Causal 2nd-order Butterworth, started in its steady state for the first sample."""
    from scipy.signal import butter, lfilter, lfilter_zi

    b, a = butter(2, cutoff_hz / (sample_rate / 2.0))
    zi = lfilter_zi(b, a)
    return np.column_stack(
        [lfilter(b, a, col, zi=zi * col[0])[0] for col in np.asarray(x, dtype=float).T]
    )


def _resample_at(data: NDArray, shift: NDArray) -> NDArray:
    """Rows interpolated at sample positions ``k + shift[k]`` (clipped to ±0.45 and to
    the record); quaternions by normalised linear interpolation, the grasp status from
    the nearest sample."""
    n = len(data)
    at = np.clip(np.arange(n) + np.clip(shift, -0.45, 0.45), 0.0, n - 1.0)
    lo = np.minimum(np.floor(at).astype(int), n - 2)
    w = (at - lo)[:, None]
    a, b = data[lo], data[lo + 1]
    out = a + w * (b - a)
    qa, qb = a[:, QUATERNION], b[:, QUATERNION]
    qb = np.where((np.einsum("ij,ij->i", qa, qb) < 0.0)[:, None], -qb, qb)
    q = qa + w * (qb - qa)
    out[:, QUATERNION] = q / np.linalg.norm(q, axis=1, keepdims=True)
    nearest = np.rint(at).astype(int)
    out[:, GRASP] = data[nearest, GRASP]
    return out

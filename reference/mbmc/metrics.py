"""Error metrics of decoded motion (informative; the project's definitions).

The seed's thesis defines its measures in a chapter that is not available,
so the project fixes them here (issue 3, documented in the spec's
informative annex on coding performance). With

* ``e`` the decoded-minus-original DOF error, angles in degrees and
  positions in the file's length units, on the coding frame rate;
* ``x`` the original with each DOF's mean removed;
* ``D^k`` the k-th backward difference along time (``D x[n] = x[n] -
  x[n-1]``; only the frames where it is defined, so ``D^k`` of N frames
  has N - k of them);

the measures are

* ``SNR  = 10 log10(sum x^2 / sum e^2)``;
* ``VPSNR = 10 log10(sum_k a_k sum (D^k x)^2 / sum_k a_k sum (D^k e)^2)``,
  k = 0..3, a = (0.25, 0.5, 1, 2.25) (the seed's coefficients): errors in
  velocity, acceleration and jerk count more, so synthetic jitter is
  penalised as the seed intends;
* joint position error: the Euclidean distance between the world
  positions of every joint (and End Site, by default: otherwise the last
  rotation of every chain would go unmeasured) in the two motions, by
  forward kinematics, RMS over all frames and points and the maximum, in
  centimetres (``length_unit_cm`` converts the file's unit).

* position VPSNR: the VPSNR formula above with the same weights, on the
  world positions of those joints and End Sites (every coordinate of every
  point is one column; no wrap rule). It measures smoothness as VPSNR does
  but cannot see Euler branches or whole turns, so it is the smoothness
  figure to compare coders that choose angles differently. The ratio has no
  unit, so the length unit does not matter.

Sums run over every frame and every DOF together (angles and positions in
one sum, as the definition says).

The reference (issue 12). An honest figure compares the decoded motion with
the input as the user gave it: the file's own samples at the coded instants
(:func:`mbmc.motion.signal.sample_original`: plain decimation when the
coded rate divides the input rate, else an unfiltered cubic through the
input), not the encoder's prepared input (low-pass filtered, Euler angles
switched to the continuous branch). :func:`evaluate` does that whenever it
is given the original ``Motion``; a figure against a ``PreparedMotion``
(also the default for an ``EncodeResult`` given no reference) is labelled
``"prepared"`` in the result's ``reference`` entry.

Whole turns. A rotation error is taken modulo 360 degrees, into
[-180, 180), and so is its first difference before the higher ones are
formed from it (``D^k e = D^(k-1) wrap(D e)``): a decoded angle of 181 for
an original -179 is a 2 degree error, not 360 (the same rotation; it
happens when tables trained on other clips hold angles unwrapped onto
another branch), and a decoded angle that changes branch between two frames
has not moved. Pass ``rotation`` (a per-DOF mask; :func:`evaluate` takes it
from the reference skeleton) to get this; without it every DOF is compared
as a plain number. An interpolation that really sweeps a joint through a
turn still shows, in the intermediate frames and in the joint position
error.

Infinite values. When ``e`` is zero the ratios are ``inf``; when the
original does not move and ``e`` is not zero they are ``-inf``; when both
are zero (a still motion decoded exactly) they are ``inf``. JSON has no
infinity: :func:`json_safe` writes these as ``null``.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ParameterError
from .syntax.steps import step_value
from .motion.fk import forward_kinematics
from .motion.signal import sample_original

VPSNR_WEIGHTS = (0.25, 0.5, 1.0, 2.25)
REFERENCE_ORIGINAL = "original"   # the file's samples at the coded instants
REFERENCE_PREPARED = "prepared"   # the encoder's filtered, Euler-continuous input
REFERENCE_GIVEN = "given"         # an array the caller chose


def backward_difference(values: np.ndarray, k: int) -> np.ndarray:
    """``D^k`` along axis 0, on the frames where it is defined."""
    return np.diff(values, n=k, axis=0) if k else values


def ratio_db(signal_energy: float, error_energy: float) -> float:
    """10 log10(signal / error), with the infinite cases of the module docstring."""
    if error_energy <= 0.0:
        return math.inf
    if signal_energy <= 0.0:
        return -math.inf
    return 10.0 * math.log10(signal_energy / error_energy)


def snr_db(original: np.ndarray, decoded: np.ndarray, rotation=None) -> float:
    x, e = _signal_and_error(original, decoded, rotation)
    return ratio_db(float(np.sum(x * x)), float(np.sum(e * e)))


def vpsnr_db(original: np.ndarray, decoded: np.ndarray, rotation=None,
             weights: tuple[float, ...] = VPSNR_WEIGHTS) -> float:
    x, e = _signal_and_error(original, decoded, rotation)
    velocity = angle_error(backward_difference(e, 1), rotation)
    signal = error = 0.0
    for k, a in enumerate(weights):
        dx = backward_difference(x, k)
        de = backward_difference(velocity, k - 1) if k else e
        signal += a * float(np.sum(dx * dx))
        error += a * float(np.sum(de * de))
    return ratio_db(signal, error)


def joint_errors_cm(skeleton, original: np.ndarray, decoded: np.ndarray, *,
                    length_unit_cm: float = 1.0, include_end_sites: bool = True) -> tuple[float, float]:
    """(RMS, max) joint position error in cm, from forward kinematics of both motions."""
    a = forward_kinematics(skeleton, original, include_end_sites=include_end_sites)
    b = forward_kinematics(skeleton, decoded, include_end_sites=include_end_sites)
    return position_errors_cm(a, b, length_unit_cm)


def position_errors_cm(a: np.ndarray, b: np.ndarray, length_unit_cm: float = 1.0) -> tuple[float, float]:
    """(RMS, max) distance in cm between two (frames, points, 3) position arrays."""
    if not (length_unit_cm > 0 and math.isfinite(length_unit_cm)):
        raise ParameterError(f"length_unit_cm must be a positive number, got {length_unit_cm}")
    distance = np.sqrt(np.sum((a - b) ** 2, axis=2)) * length_unit_cm
    if distance.size == 0:
        return 0.0, 0.0
    return float(np.sqrt(np.mean(distance ** 2))), float(distance.max())


def position_vpsnr_db(skeleton, original: np.ndarray, decoded: np.ndarray, *,
                      include_end_sites: bool = True) -> float:
    """VPSNR on joint (and End Site) world positions (module docstring)."""
    a = forward_kinematics(skeleton, original, include_end_sites=include_end_sites)
    b = forward_kinematics(skeleton, decoded, include_end_sites=include_end_sites)
    return _flat_vpsnr(a, b)


def _flat_vpsnr(a: np.ndarray, b: np.ndarray) -> float:
    """VPSNR of (frames, points, 3) positions, every coordinate one column."""
    return vpsnr_db(a.reshape(a.shape[0], -1), b.reshape(b.shape[0], -1))


def dequantise(samples: np.ndarray, steps) -> np.ndarray:
    """Integer samples times each DOF's step; ``steps`` are (mantissa, exponent) pairs."""
    samples = np.asarray(samples)
    scale = np.array([step_value(step) for step in steps], dtype=np.float64)
    if samples.ndim != 2 or samples.shape[1] != scale.size:
        raise ParameterError(f"samples of shape {samples.shape} do not match {scale.size} DOF steps")
    return samples.astype(np.float64) * scale


def evaluate(decoded, reference=None, *, steps=None, skeleton=None, length_unit_cm: float = 1.0,
             include_end_sites: bool = True, frame_rate: float | None = None,
             decoded_skeleton=None) -> dict:
    """Every metric of the module docstring, as a dict (floats, and the
    ``reference`` label of the module docstring).

    Rotation errors are taken modulo 360 degrees when a skeleton is known
    (module docstring). ``decoded`` is one of: an encoder ``EncodeResult`` (its reconstruction,
    dequantised with its steps; ``reference`` defaults to the prepared
    motion it coded, labelled so), a decoder ``DecodedStream`` (steps from
    its sequence header), an integer (frames, DOFs) array with ``steps``, or
    a float array in DOF units. ``reference`` is the original ``Motion`` (at
    any rate: it is taken to the decoded motion's coded instants, whose rate
    comes from the result or stream, or ``frame_rate`` for arrays, and
    defaults to the reference's own rate), a ``PreparedMotion``, or a float
    array at the coded instants (then pass ``skeleton`` for the joint
    figures; without one they are None). ``decoded_skeleton`` is the skeleton the
    decoded motion is posed on when it is not the reference's (a stream whose
    layout, named by hash, carries other bone lengths): its joint positions
    are then those a user of the decoded file sees.
    """
    values, default_reference, coded_rate = _decoded_values(decoded, steps)
    reference = default_reference if reference is None else reference
    if reference is None:
        raise ParameterError("evaluate needs a reference motion")
    original, ref_skeleton, label = _reference_values(reference, frame_rate or coded_rate)
    skeleton = skeleton or ref_skeleton
    if values.shape != original.shape:
        raise ParameterError(f"decoded motion has shape {values.shape} (frames, DOFs) but the "
                             f"reference has {original.shape}")
    rotation = skeleton.dof_is_rotation if skeleton is not None else None
    error = angle_error(values - original, rotation)
    out = {
        "reference": label,
        "frames": int(values.shape[0]),
        "dofs": int(values.shape[1]),
        "snr_db": snr_db(original, values, rotation),
        "vpsnr_db": vpsnr_db(original, values, rotation),
        "dof_rms_error": float(np.sqrt(np.mean(error ** 2))) if values.size else 0.0,
        "dof_max_error": float(np.abs(error).max()) if values.size else 0.0,
        "joint_rms_cm": None,
        "joint_max_cm": None,
        "position_vpsnr_db": None,
    }
    if skeleton is not None:
        a = forward_kinematics(skeleton, original, include_end_sites=include_end_sites)
        b = forward_kinematics(decoded_skeleton or skeleton, values, include_end_sites=include_end_sites)
        out["joint_rms_cm"], out["joint_max_cm"] = position_errors_cm(a, b, length_unit_cm)
        out["position_vpsnr_db"] = _flat_vpsnr(a, b)
    return out


def json_safe(value):
    """``value`` with every non-finite float replaced by None (JSON has no infinity)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def angle_error(error: np.ndarray, rotation) -> np.ndarray:
    """``error`` with the rotation DOFs' columns taken modulo 360 into [-180, 180)."""
    if rotation is None:
        return error
    rotation = np.asarray(rotation, dtype=bool)
    if rotation.shape != (error.shape[1],):
        raise ParameterError(f"rotation mask has {rotation.size} entries for {error.shape[1]} DOFs")
    out = error.copy()
    out[:, rotation] = np.mod(error[:, rotation] + 180.0, 360.0) - 180.0
    return out


def _signal_and_error(original, decoded, rotation=None) -> tuple[np.ndarray, np.ndarray]:
    original = np.asarray(original, dtype=np.float64)
    decoded = np.asarray(decoded, dtype=np.float64)
    if original.shape != decoded.shape or original.ndim != 2:
        raise ParameterError(f"original {original.shape} and decoded {decoded.shape} must both be "
                             f"(frames, DOFs) arrays of the same shape")
    x = original - original.mean(axis=0) if original.shape[0] else original
    return x, angle_error(decoded - original, rotation)


def _decoded_values(decoded, steps) -> tuple[np.ndarray, object, float | None]:
    """(values in DOF units, default reference, coded frame rate when known)."""
    if hasattr(decoded, "reconstruction") and hasattr(decoded, "prepared"):  # EncodeResult
        prepared = decoded.prepared
        return dequantise(decoded.reconstruction, prepared.steps), prepared, float(prepared.frame_rate)
    if hasattr(decoded, "samples") and hasattr(decoded, "seq"):  # DecodedStream
        seq = decoded.seq
        return dequantise(decoded.samples(), seq.dof_steps), None, seq.frame_rate_num / seq.frame_rate_den
    array = np.asarray(decoded)
    if steps is not None:
        return dequantise(array, steps), None, None
    if array.ndim != 2 or not np.issubdtype(array.dtype, np.number):
        raise ParameterError(f"decoded motion must be a (frames, DOFs) numeric array, got {array.shape}")
    return array.astype(np.float64), None, None


def _reference_values(reference, coded_rate: float | None) -> tuple[np.ndarray, object, str]:
    """(reference values at the coded instants, skeleton or None, label)."""
    if hasattr(reference, "samples") and hasattr(reference, "motion"):  # PreparedMotion
        return reference.motion.values, reference.motion.skeleton, REFERENCE_PREPARED
    if hasattr(reference, "skeleton") and hasattr(reference, "values"):  # Motion
        if coded_rate is not None:
            reference = sample_original(reference, coded_rate)
        return reference.values, reference.skeleton, REFERENCE_ORIGINAL
    return np.asarray(reference, dtype=np.float64), None, REFERENCE_GIVEN

"""Analyses of ship, cage and tension records: plain functions on NumPy arrays.

Spectra (Welch), transfer-function estimates with confidence intervals, natural
frequencies, snap-load detection, strain-wave echoes and model-versus-measured
statistics, as used by Driscoll, Lueck & Nahon (2000).  Units are SI: time in s,
frequency in Hz, phase in rad; a spectral density of a signal in unit u is in u²/Hz,
one-sided (its integral over f ≥ 0 is the variance).  Strain-wave speeds with confidence
intervals (from echo spacing or harmonic spacing) are in :mod:`harness.calibration.estimates`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal, stats

from models.tether.snap_load import MIN_RISE_RATE, RETENSION_FRACTION, SLACK_FRACTION


# ---------------------------------------------------------------------------------------
# Spectra
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Spectrum:
    """One-sided Welch spectral density.

    frequency [Hz]; density [u²/Hz] for a signal in unit u; n_averages: the equivalent
    number of independent segment averages (overlap-corrected, see
    :func:`equivalent_averages`), so the relative standard error of ``density`` is
    ≈ 1/sqrt(n_averages).
    """

    frequency: np.ndarray
    density: np.ndarray
    n_averages: float


def analysis_window(time: np.ndarray, ramp: float) -> np.ndarray:
    """The analysis window after the fade-in (the report's): samples at t >= t0 + ramp,
    the whole run if that leaves fewer than 2."""
    keep = time >= time[0] + ramp
    return keep if np.count_nonzero(keep) >= 2 else np.ones_like(keep)


def _segments(n: int, dt: float, segment_duration: float, overlap: float) -> tuple[int, int]:
    """Welch segment length and overlap in samples; ValueError if the record is short."""
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"overlap must be in [0, 1), got {overlap}")
    nperseg = int(round(segment_duration / dt))
    if nperseg < 8 or nperseg > n:
        raise ValueError(f"segment of {segment_duration:g} s = {nperseg} samples must be "
                         f"at least 8 samples and no longer than the record ({n} samples)")
    return nperseg, int(round(overlap * nperseg))


def band_mask(frequency: np.ndarray, band: tuple[float, float]) -> np.ndarray:
    """Which of the frequencies [Hz] lie in ``band`` = (low, high) [Hz], both ends included."""
    return (frequency >= band[0]) & (frequency <= band[1])


def equivalent_averages(n: int, nperseg: int, noverlap: int, window: str = "hann") -> float:
    """Equivalent number of independent averages of a Welch estimate (Welch 1967).

    K = number of segments; ρ(j) = Σ w[i] w[i + jS] / Σ w[i]² the correlation of the
    windows of segments j steps apart (S = nperseg - noverlap);
    ``n_d = K / (1 + 2 Σ_{j=1}^{K-1} (1 - j/K) ρ(j)²)``.  With a Hann window and 50 %
    overlap ρ(1) = 1/6 and n_d ≈ 0.95 K.
    """
    step = nperseg - noverlap
    count = (n - noverlap) // step
    weights = signal.get_window(window, nperseg)
    lags = np.arange(1, count)
    lags = lags[lags * step < nperseg]
    rho = np.array([np.dot(weights[: nperseg - j * step], weights[j * step:])
                    for j in lags]) / np.dot(weights, weights)
    return count / (1.0 + 2.0 * np.sum((1.0 - lags / count) * rho**2))


def welch_spectrum(x: np.ndarray, dt: float, *, segment_duration: float = 100.0,
                   overlap: float = 0.5, window: str = "hann", detrend: str = "constant") -> Spectrum:
    """Welch spectral density of x sampled every dt [s] (``scipy.signal.welch``).

    Segments of ``segment_duration`` s (resolution 1/segment_duration Hz; the default
    100 s gives 0.01 Hz, 15 bins across the 0.1-0.25 Hz wave band), ``overlap``
    fraction, ``window``, removed per segment: its mean (``detrend = "constant"``) or its
    least-squares line (``"linear"``: a drift, e.g. the cage heave of a lowering, would
    leak through the window into the low bins).
    """
    x = np.asarray(x, dtype=float)
    nperseg, noverlap = _segments(len(x), dt, segment_duration, overlap)
    frequency, density = signal.welch(x, fs=1.0 / dt, window=window, nperseg=nperseg,
                                      noverlap=noverlap, detrend=detrend)
    return Spectrum(frequency, density,
                    equivalent_averages(len(x), nperseg, noverlap, window))


def welch_segment_samples(dt: float, segment_duration: float) -> int:
    """Samples in one Welch segment of ``segment_duration`` s at step dt [s], as
    :func:`welch_spectrum` and :func:`transfer_function` take them (at least 8 needed)."""
    return int(round(segment_duration / dt))


def welch_top_frequency(dt: float, segment_duration: float) -> float:
    """The highest frequency [Hz] of a Welch spectrum with segments of
    ``segment_duration`` s at step dt [s]: the Nyquist frequency 1/(2 dt) for an even
    number of samples a segment, half a bin below it for an odd one."""
    nperseg = welch_segment_samples(dt, segment_duration)
    return (nperseg // 2) / (nperseg * dt)


def max_step_for_frequency(frequency: float, segment_duration: float) -> float:
    """The largest step dt [s] at which a Welch spectrum with ``segment_duration`` s
    segments reaches ``frequency`` [Hz] whatever the parity of its segments:
    1/(2 f + 1/segment_duration) (:func:`welch_top_frequency` ≥ 1/(2 dt) − 1/(2 T_seg))."""
    return 1.0 / (2.0 * frequency + 1.0 / segment_duration)


def _parabolic_offset(values: np.ndarray, index: int) -> float:
    """Sub-sample offset (in samples, |offset| ≤ ½) of the vertex of the parabola
    through values[index-1 : index+2]; 0 at the ends or when the three are collinear."""
    if index <= 0 or index >= len(values) - 1:
        return 0.0
    left, centre, right = values[index - 1: index + 2]
    curvature = left - 2.0 * centre + right
    return 0.0 if curvature == 0.0 else float(np.clip(0.5 * (left - right) / curvature,
                                                      -0.5, 0.5))


def _log_density(spectrum: Spectrum) -> np.ndarray:
    """log10 of the density, floored 12 decades below its maximum (round-off level)."""
    floor = 1.0e-12 * max(float(spectrum.density.max()), 1.0e-300)
    return np.log10(np.maximum(spectrum.density, floor))


def spectral_peaks(spectrum: Spectrum, *, f_min: float = 0.0, f_max: float | None = None,
                   prominence: float = 1.0) -> np.ndarray:
    """Frequencies [Hz] of the peaks of a spectrum, ascending.

    A peak is a local maximum of log10(density) (floored 12 decades below the maximum,
    so round-off does not make peaks) that stands ``prominence`` decades (default 1: a
    factor of 10) above the higher of the troughs on either side
    (``scipy.signal.find_peaks`` prominence), with f_min ≤ f ≤ f_max.  Each frequency
    is refined by the vertex of a parabola through the log density of the peak bin and
    its two neighbours (resolution better than one bin for smooth peaks).
    """
    log_density = _log_density(spectrum)
    peaks, _ = signal.find_peaks(log_density, prominence=prominence)
    step = spectrum.frequency[1] - spectrum.frequency[0]
    found = np.array([spectrum.frequency[i] + step * _parabolic_offset(log_density, i)
                      for i in peaks])
    upper = np.inf if f_max is None else f_max
    return found[(found >= f_min) & (found <= upper)]


@dataclass(frozen=True)
class Harmonic:
    """An odd harmonic of the excitation: order, expected = order·f_excitation [Hz],
    frequency [Hz] of the spectral maximum within ±half_width of it, and the fraction of
    the total variance in that window."""

    order: int
    expected: float
    frequency: float
    variance_fraction: float


def odd_harmonics(spectrum: Spectrum, f_excitation: float, *,
                  orders: tuple[int, ...] = (3, 5),
                  half_width: float | None = None) -> list[Harmonic]:
    """The odd harmonics of an excitation peak f_excitation [Hz] in a spectrum.

    Quadratic drag on the cage, |ż|ż ≈ an odd series in ż, puts variance at 3f, 5f, …
    (the paper: 0.44 and 0.73 Hz for a 0.15 Hz peak, 4.6 % and 0.3 % of the cage
    acceleration variance).  Each window is expected ± half_width (default
    f_excitation/4); the variance fraction is the window's share of ∫ density df.
    Orders must be odd and the windows inside the spectrum.
    """
    half_width = f_excitation / 4.0 if half_width is None else half_width
    total = float(np.sum(spectrum.density))
    result = []
    for order in orders:
        if order < 1 or order % 2 == 0:
            raise ValueError(f"harmonic orders must be odd and positive, got {order}")
        expected = order * f_excitation
        if expected + half_width > spectrum.frequency[-1]:
            raise ValueError(f"harmonic {order} at {expected:g} Hz lies beyond the "
                             f"spectrum ({spectrum.frequency[-1]:g} Hz)")
        window = np.abs(spectrum.frequency - expected) <= half_width
        inside = spectrum.density[window]
        result.append(Harmonic(order, expected,
                               float(spectrum.frequency[window][np.argmax(inside)]),
                               float(np.sum(inside)) / total))
    return result


def odd_harmonics_reach(f_excitation: float, orders: tuple[int, ...] = (3, 5),
                        half_width: float | None = None) -> float:
    """The highest frequency [Hz] :func:`odd_harmonics` looks at: the top of the window of
    the highest order, max(order)·f_excitation + half_width (default f_excitation/4).
    The spectrum must reach it (its last frequency at least this), else odd_harmonics
    raises."""
    half_width = f_excitation / 4.0 if half_width is None else half_width
    return max(orders) * f_excitation + half_width


# ---------------------------------------------------------------------------------------
# Transfer-function estimate
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class TransferFunction:
    """Transfer-function estimate from x to y over a frequency band.

    frequency [Hz]; response H = C_xy/C_xx (complex, [y]/[x]); coherence γ²;
    n_averages n_d (overlap-corrected); radius r of the confidence circle about H in
    the complex plane at ``confidence`` (see :func:`transfer_function`).
    Phase convention: ``phase`` < 0 when y lags x (numpy FFT, exp(-iωt) kernel).
    """

    frequency: np.ndarray
    response: np.ndarray
    coherence: np.ndarray
    n_averages: float
    radius: np.ndarray
    confidence: float

    @property
    def magnitude(self) -> np.ndarray:
        """|H| [y]/[x]."""
        return np.abs(self.response)

    @property
    def phase(self) -> np.ndarray:
        """arg H [rad], unwrapped along frequency."""
        return np.unwrap(np.angle(self.response))

    @property
    def relative_error(self) -> np.ndarray:
        """Bendat & Piersol normalised random error of |H| (and s.d. of phase in rad):
        ε = sqrt(1 - γ²)/(|γ| sqrt(2 n_d))."""
        gamma2 = self.coherence
        return np.sqrt((1.0 - gamma2) / gamma2) / math.sqrt(2.0 * self.n_averages)

    def magnitude_interval(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of |H|: |H| ∓ r (lower clipped at 0)."""
        return np.maximum(self.magnitude - self.radius, 0.0), self.magnitude + self.radius

    def phase_interval(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the phase [rad]: phase ∓ arcsin(r/|H|)
        (± π where the circle encloses the origin)."""
        ratio = self.radius / self.magnitude
        half = np.where(ratio < 1.0, np.arcsin(np.minimum(ratio, 1.0)), math.pi)
        return self.phase - half, self.phase + half


def transfer_function(x: np.ndarray, y: np.ndarray, dt: float, *,
                      band: tuple[float, float] | None = (0.1, 0.25),
                      segment_duration: float = 100.0, overlap: float = 0.5,
                      window: str = "hann", confidence: float = 0.95,
                      detrend: str = "constant") -> TransferFunction:
    """Transfer-function estimate H = C_xy/C_xx from input x to output y (the paper's
    eq. 21, e.g. x = ship heave Z_S, y = cage heave Z_C), both sampled every dt [s].

    Cross- and auto-spectra by Welch averaging (``scipy.signal.csd``/``welch``, same
    segments and per-segment ``detrend`` as :func:`welch_spectrum`), coherence
    γ² = |C_xy|²/(C_xx C_yy), restricted to ``band`` [Hz] (None: all frequencies).

    Confidence interval (Bendat & Piersol, *Random Data*, 4th ed., §9.2.4): with
    probability ``confidence`` the true H lies in the circle of radius
    ``r = |H| sqrt( 2/(n - 2) · F(2, n - 2; confidence) · (1 - γ²)/γ² )`` about the
    estimate, n = 2 n_d degrees of freedom, n_d the overlap-corrected number of
    averages (:func:`equivalent_averages`), F the F-distribution quantile.  Hence
    |H| ∈ [|H| - r, |H| + r] and phase ∈ phase ± arcsin(r/|H|).  For large n_d this
    is the Gaussian form with ε = sqrt(1 - γ²)/(|γ| sqrt(2 n_d)):
    r ≈ sqrt(χ²₂(confidence))·ε·|H| = 2.45 ε |H| at 95 % (a joint region, so each of
    the magnitude and phase intervals alone covers the truth more often than 95 %).
    The estimate is biased where the resolution (1/segment_duration) does not resolve
    the response, and where noise is on x rather than on y.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape:
        raise ValueError(f"x and y differ in shape: {x.shape} vs {y.shape}")
    nperseg, noverlap = _segments(len(x), dt, segment_duration, overlap)
    options = dict(fs=1.0 / dt, window=window, nperseg=nperseg, noverlap=noverlap, detrend=detrend)
    frequency, pxx = signal.welch(x, **options)
    _, pyy = signal.welch(y, **options)
    _, pxy = signal.csd(x, y, **options)
    keep = np.ones(len(frequency), dtype=bool) if band is None else band_mask(frequency, band)
    if not keep.any() or np.any(pxx[keep] <= 0.0) or np.any(pyy[keep] <= 0.0):
        raise ValueError("no frequencies in the band, or x or y has no power there")
    response = pxy[keep] / pxx[keep]
    coherence = np.abs(pxy[keep]) ** 2 / (pxx[keep] * pyy[keep])
    n_averages = equivalent_averages(len(x), nperseg, noverlap, window)
    dof = 2.0 * n_averages - 2.0
    quantile = stats.f.ppf(confidence, 2.0, dof)
    radius = np.abs(response) * np.sqrt(2.0 / dof * quantile * (1.0 - coherence)
                                        / coherence)
    return TransferFunction(frequency[keep], response, coherence, n_averages, radius,
                            confidence)


def natural_frequencies_from_phase(frequency: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """Frequencies [Hz] where an unwrapped phase [rad] passes an odd multiple of 90°.

    For a response dominated by a lightly damped mode, the phase passes -90° (then
    -270°, …) at each natural frequency (the paper's "90° phase shift").  Crossings are
    located by linear interpolation between bins, in either direction, ascending.
    Noise near a crossing can add crossings: restrict to coherent bins first.
    """
    frequency = np.asarray(frequency, dtype=float)
    scaled = (np.asarray(phase, dtype=float) + 0.5 * math.pi) / math.pi  # integer there
    crossings = []
    for i in np.flatnonzero(np.floor(scaled[:-1]) != np.floor(scaled[1:])):
        low, high = sorted((scaled[i], scaled[i + 1]))
        for level in range(math.floor(low) + 1, math.floor(high) + 1):
            fraction = (level - scaled[i]) / (scaled[i + 1] - scaled[i])
            crossings.append(frequency[i] + fraction * (frequency[i + 1] - frequency[i]))
    return np.array(crossings)


# ---------------------------------------------------------------------------------------
# Snap loads and strain-wave echoes
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class SnapEvent:
    """A slack interval followed by a steep re-tension.

    slack_start, slack_end [s]: first and last sample below the slack threshold;
    retension_time [s]: first sample back above the re-tension level; rise_rate [N/s]:
    mean rate of rise from slack_end to retension_time; peak_time [s], peak_tension [N]:
    maximum of the tension within the peak window after re-tension.
    """

    slack_start: float
    slack_end: float
    retension_time: float
    rise_rate: float
    peak_time: float
    peak_tension: float


def _first_true(mask: np.ndarray, start: int) -> int | None:
    """Index of the first True of mask at or after start, or None."""
    found = np.flatnonzero(mask[start:])
    return int(start + found[0]) if found.size else None


def detect_snap_loads(time: np.ndarray, tension: np.ndarray, *,
                      static_tension: float | np.ndarray | None = None, threshold: float | None = None,
                      threshold_fraction: float = SLACK_FRACTION, retension_fraction: float = RETENSION_FRACTION,
                      min_rise_rate: float | None = None, echo_window: float | np.ndarray = 0.0,
                      peak_window: float = 2.0) -> list[SnapEvent]:
    """Snap loads in a tension record [N] sampled at times [s].

    The defaults are the project's one definition of a snap load
    (:mod:`models.tether.snap_load`), the one TetherCage's ``snap.count`` applies to
    ``tension.cage``; with ``static_tension`` W_CG + W_ROV and ``echo_window`` 2L/c this
    finds exactly the snap loads ``snap.count`` counts.

    - static_tension T_s [N]: one value, or one per sample (a deployed length that changes
      over the record: the levels below follow it, the rise rate's the T_s at re-tension);
      default the median of the record;
    - slack: tension < ``threshold`` [N] (default ``threshold_fraction`` · T_s, 1 %);
    - re-tension: the tension next rises to ``retension_fraction`` · T_s (25 %); the
      slack interval runs from the first sample below the threshold to the last one
      before that (hysteresis: flicker about the threshold does not split it);
    - a snap needs a steep rise: mean rate from the slack end to re-tension at least
      ``min_rise_rate`` [N/s] (default 5·T_s per second — a wave-driven re-tension at
      ≤ 0.25 Hz rises at ~2π·0.25·T_s ≈ 1.6·T_s/s; a snap rises within a fraction of the
      strain-wave transit time);
    - echoes: a snap whose re-tension follows the previous snap's (reported or echo) by
      no more than ``echo_window`` [s] (one value, or one per sample: the window of a
      re-tension at that sample) is that snap's echo and is left out (default 0: none);
    - the peak is the maximum within ``peak_window`` s after re-tension (cut at the next
      slack).

    Slack intervals that touch either end of the record are left out (no start or no
    re-tension).  Times have the resolution of the samples.
    """
    time = np.asarray(time, dtype=float)
    tension = np.asarray(tension, dtype=float)
    static = np.broadcast_to(float(np.median(tension)) if static_tension is None
                             else np.asarray(static_tension, dtype=float), tension.shape)
    threshold = (threshold_fraction * static if threshold is None
                 else np.broadcast_to(float(threshold), tension.shape))
    retension = retension_fraction * static
    min_rate = (MIN_RISE_RATE * static if min_rise_rate is None
                else np.broadcast_to(float(min_rise_rate), tension.shape))
    echo = np.broadcast_to(np.asarray(echo_window, dtype=float), tension.shape)
    bad = np.flatnonzero(~((0.0 < threshold) & (threshold < retension)))
    if bad.size:
        raise ValueError(f"need 0 < threshold ({threshold[bad[0]]:g} N) < re-tension level "
                         f"({retension[bad[0]]:g} N)")
    below, above = tension < threshold, tension >= retension
    events: list[SnapEvent] = []
    last_snap = -math.inf
    start = _first_true(below, 0)
    while start is not None:
        cross = _first_true(above, start)
        if cross is None:
            break
        end = start + int(np.flatnonzero(below[start:cross])[-1])
        following = _first_true(below, cross)
        stop = len(time) if following is None else following
        stop = min(stop, int(np.searchsorted(time, time[cross] + peak_window, "right")))
        rate = (tension[cross] - tension[end]) / (time[cross] - time[end])
        if start > 0 and rate >= min_rate[cross]:
            if time[cross] - last_snap > echo[cross]:
                peak = cross + int(np.argmax(tension[cross:stop]))
                events.append(SnapEvent(float(time[start]), float(time[end]),
                                        float(time[cross]), float(rate), float(time[peak]),
                                        float(tension[peak])))
            last_snap = time[cross]
        start = following
    return events


def echo_times(time: np.ndarray, record: np.ndarray, start: float, end: float, *,
               min_separation: float, height_fraction: float = 0.3) -> np.ndarray:
    """Times [s] of the jerks in a record between start and end [s], ascending.

    After a snap the strain wave runs up and down the tether; each arrival at the ship
    (or the cage) changes tension (or cage acceleration) rapidly, every round trip 2L/c
    (the paper's Fig. 9).  Jerks are the peaks of |d record/dt| (``numpy.gradient`` over
    the whole record, so a jerk at ``start`` is found) at least ``height_fraction`` of
    the window's largest and ``min_separation`` s apart
    (choose about half the expected 2L/c), each refined by a parabola through the peak
    and its neighbours.  Feed the times to
    :func:`harness.calibration.estimates.wave_speed_from_echoes`.
    """
    time = np.asarray(time, dtype=float)
    window = (time >= start) & (time <= end)
    if window.sum() < 3:
        raise ValueError(f"fewer than 3 samples between {start:g} s and {end:g} s")
    rate = np.abs(np.gradient(np.asarray(record, dtype=float), time))
    step = float(np.median(np.diff(time[window])))
    peaks, _ = signal.find_peaks(rate, height=height_fraction * rate[window].max(),
                                 distance=max(1, int(round(min_separation / step))))
    peaks = peaks[window[peaks]]
    return np.array([time[i] + step * _parabolic_offset(rate, i) for i in peaks])


# ---------------------------------------------------------------------------------------
# Model versus measured
# ---------------------------------------------------------------------------------------

def estimate_lag(reference: np.ndarray, delayed: np.ndarray, dt: float,
                 max_lag: float) -> float:
    """Lag τ [s], |τ| ≤ max_lag, maximising the cross-correlation of two records.

    ``delayed(t) ≈ reference(t - τ)``: τ > 0 when ``delayed`` lags ``reference``.  Both
    on the same grid of step dt [s]; means removed; the correlation peak is refined by a
    parabola (sub-sample τ).
    """
    a = np.asarray(delayed, dtype=float) - np.mean(delayed)
    b = np.asarray(reference, dtype=float) - np.mean(reference)
    correlation = signal.correlate(a, b, mode="full", method="fft")
    lags = signal.correlation_lags(len(a), len(b), mode="full")
    allowed = np.abs(lags) <= max_lag / dt
    correlation, lags = correlation[allowed], lags[allowed]
    best = int(np.argmax(correlation))
    return (lags[best] + _parabolic_offset(correlation, best)) * dt


@dataclass(frozen=True)
class Comparison:
    """Model-minus-measured statistics on a common grid.

    sigma_diff: standard deviation of (model - measured) [u]; rms_measured: rms of the
    measured fluctuation about its mean [u]; ratio = sigma_diff/rms_measured (the
    paper: 0.12 for cage position, 0.28 for tension without the wake model); lag [s]:
    the shift removed (model lagged the measurement by ``lag``); n_samples compared.
    """

    sigma_diff: float
    rms_measured: float
    ratio: float
    lag: float
    n_samples: int


def compare_records(t_model: np.ndarray, y_model: np.ndarray, t_measured: np.ndarray,
                    y_measured: np.ndarray, *, dt: float | None = None,
                    max_lag: float = 0.0) -> Comparison:
    """Compare a simulated and a measured record (the paper's σ_diff and its ratio).

    Both are linearly interpolated onto a common uniform grid of step ``dt`` [s]
    (default: the median measured step) over the times both cover.  With
    ``max_lag`` > 0 the model is first shifted by the lag of :func:`estimate_lag`
    (|lag| ≤ max_lag), so a pure timing offset is not counted as error.
    """
    t_model, t_measured = np.asarray(t_model, float), np.asarray(t_measured, float)
    step = float(np.median(np.diff(t_measured))) if dt is None else dt
    lag = 0.0
    if max_lag > 0.0:
        grid = _common_grid(t_model, t_measured, step)
        lag = estimate_lag(np.interp(grid, t_measured, y_measured),
                           np.interp(grid, t_model, y_model), step, max_lag)
    grid = _common_grid(t_model - lag, t_measured, step)
    measured = np.interp(grid, t_measured, y_measured)
    difference = np.interp(grid, t_model - lag, y_model) - measured
    sigma_diff, rms = float(np.std(difference)), float(np.std(measured))
    return Comparison(sigma_diff, rms, sigma_diff / rms, lag, len(grid))


def _common_grid(t_a: np.ndarray, t_b: np.ndarray, step: float) -> np.ndarray:
    start, stop = max(t_a[0], t_b[0]), min(t_a[-1], t_b[-1])
    if stop - start < 2.0 * step:
        raise ValueError(f"the records overlap for {max(stop - start, 0.0):g} s only")
    return start + step * np.arange(int(math.floor((stop - start) / step)) + 1)

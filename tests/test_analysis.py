"""Tests of harness.analyses.analysis on signals with known answers."""

import math

import numpy as np
import pytest
from scipy import signal
from scipy.optimize import brentq

from harness.analyses import analysis
from harness.calibration import estimates as calibration

STATIC = 40.0e3  # N, cage in-water weight order (ROPOS 43 kN)
LENGTH = 1730.0  # m, the paper's validation depth
WAVE_SPEED = 3870.0  # m/s
ROUND_TRIP = 2.0 * LENGTH / WAVE_SPEED  # 0.894 s


# ---------------------------------------------------------------------------------------
# Spectra
# ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("f0", [0.1537, 0.15, 1.2345])
def test_sine_spectrum_peak_and_variance(f0):
    dt, amplitude = 0.05, 0.8
    x = amplitude * np.sin(2 * math.pi * f0 * np.arange(0.0, 4000.0, dt) + 0.4)
    spectrum = analysis.welch_spectrum(x, dt, segment_duration=100.0)
    peaks = analysis.spectral_peaks(spectrum, prominence=2.0)
    # Parabolic interpolation on the log of a Hann main lobe: bias measured < 0.015 bin;
    # allow 0.1 bin (0.001 Hz).
    assert peaks == pytest.approx([f0], abs=1e-3)
    variance = np.sum(spectrum.density) * (spectrum.frequency[1] - spectrum.frequency[0])
    assert variance == pytest.approx(amplitude**2 / 2, rel=0.01)


def test_white_noise_level_and_equivalent_averages():
    dt, sigma = 0.1, 2.0
    x = sigma * np.random.default_rng(0).standard_normal(200_000)
    spectrum = analysis.welch_spectrum(x, dt, segment_duration=50.0)
    inner = spectrum.density[5:-5]  # DC and Nyquist bins have other statistics
    # One-sided level σ²·2dt; the mean over ~240 bins of n_d ≈ 755 averages has a
    # relative s.d. of 1/sqrt(240·755) = 0.2 %: allow 1 %.
    assert inner.mean() == pytest.approx(sigma**2 * 2 * dt, rel=0.01)
    # The bin-to-bin relative variance is 1/n_d; its estimate over 240 bins scatters by
    # sqrt(2/240) = 9 %: allow 30 %.  Without the overlap correction n_d would be 5 %
    # larger (K = 799): the test checks the level of the correction, not its sign.
    assert np.var(inner) / inner.mean() ** 2 == pytest.approx(1 / spectrum.n_averages,
                                                              rel=0.3)


def test_odd_harmonics_of_the_excitation():
    dt, f0 = 0.05, 0.15
    t = np.arange(0.0, 3000.0, dt)
    x = (np.sin(2 * math.pi * f0 * t) + 0.1 * np.sin(2 * math.pi * 3 * f0 * t + 1.0)
         + 0.02 * np.sin(2 * math.pi * 5 * f0 * t + 2.0))
    spectrum = analysis.welch_spectrum(x, dt)
    third, fifth = analysis.odd_harmonics(spectrum, f0)
    total = 0.5 + 0.1**2 / 2 + 0.02**2 / 2
    assert (third.order, fifth.order) == (3, 5)
    assert third.frequency == pytest.approx(0.45, abs=1e-9)  # on a bin (Δf = 0.01 Hz)
    assert fifth.frequency == pytest.approx(0.75, abs=1e-9)
    # Hann leakage from the fundamental three bins away is < 1e-4 of its power at 0.45 Hz
    assert third.variance_fraction == pytest.approx(0.1**2 / 2 / total, rel=0.02)
    assert fifth.variance_fraction == pytest.approx(0.02**2 / 2 / total, rel=0.02)
    with pytest.raises(ValueError):
        analysis.odd_harmonics(spectrum, f0, orders=(2,))


def test_spectral_peaks_give_the_strain_wave_speed_from_harmonic_spacing():
    """Resonances at f_n = f_1 + (n-1)Δf, Δf = c/(2L), driven by white noise."""
    dt = 0.05
    spacing = WAVE_SPEED / (2 * LENGTH)  # 1.118 Hz
    modes = 1.17 + spacing * np.arange(4)
    noise = np.random.default_rng(2).standard_normal(80_000)
    # Q = 300: each resonance (f/Q < 0.015 Hz) is narrower than the Hann main lobe.
    x = sum(signal.lfilter(*signal.iirpeak(f, Q=300.0, fs=1 / dt), noise) for f in modes)
    spectrum = analysis.welch_spectrum(x, dt, segment_duration=100.0)
    peaks = analysis.spectral_peaks(spectrum, f_min=0.5, prominence=1.0)
    assert peaks == pytest.approx(modes, abs=0.005)  # half a bin
    c = calibration.wave_speed_from_harmonics(peaks, LENGTH)
    assert c.contains(WAVE_SPEED)
    assert c.value == pytest.approx(WAVE_SPEED, rel=0.005)


# ---------------------------------------------------------------------------------------
# Transfer-function estimate
# ---------------------------------------------------------------------------------------

def resonator(fn=0.18, zeta=0.2, dt=0.5):
    """A second-order low-pass ω²/(s² + 2ζωs + ω²), discretised by the bilinear rule."""
    wn = 2 * math.pi * fn
    return signal.bilinear([wn**2], [1.0, 2 * zeta * wn, wn**2], fs=1 / dt)


def resonator_estimate(fn, zeta, noise, seed, dt=0.5):
    """TFE of the resonator from 40 000 s of white input, white noise on the output;
    400 s segments keep the window bias well below the random error."""
    b, a = resonator(fn, zeta, dt)
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(80_000)
    y = signal.lfilter(b, a, x) + noise * rng.standard_normal(len(x))
    return analysis.transfer_function(x, y, dt, segment_duration=400.0), (b, a)


def test_transfer_function_of_a_second_order_system_and_its_interval():
    tf, system = resonator_estimate(0.18, 0.2, noise=0.5, seed=3)
    _, truth = signal.freqz(*system, worN=tf.frequency, fs=2.0)
    assert tf.frequency[0] >= 0.1 and tf.frequency[-1] <= 0.25 and len(tf.frequency) == 61
    # Magnitude and phase: every bin within 5 random errors of the truth.
    assert np.all(np.abs(tf.magnitude / np.abs(truth) - 1) < 5 * tf.relative_error)
    assert np.all(np.abs(tf.phase - np.unwrap(np.angle(truth))) < 5 * tf.relative_error)
    # The 95 % circle covers the truth in ~95 % of the 61 bins (binomial s.d. 2.8 %; the
    # residual window bias near resonance costs ~1 %): require 85 %.
    assert np.mean(np.abs(tf.response - truth) <= tf.radius) >= 0.85
    low, high = tf.magnitude_interval()
    assert np.mean((np.abs(truth) >= low) & (np.abs(truth) <= high)) >= 0.9
    # The interval is not merely wide: the normalised squared error |Ĥ - H|²/(ε|Ĥ|)² is
    # χ²₂-like with mean 2; its mean over 61 bins has s.d. 0.26: require 1.2-2.8.
    normalised = np.abs(tf.response - truth) ** 2 / (tf.relative_error * tf.magnitude) ** 2
    assert 1.2 < normalised.mean() < 2.8
    # Likewise in units of the radius: mean (|Ĥ - H|/r)² ≈ 2/χ²₂(0.95) = 0.33, s.d. of
    # the 61-bin mean 0.043 — checks the F quantile (a wrong dof would shift it).
    assert 0.21 < np.mean((np.abs(tf.response - truth) / tf.radius) ** 2) < 0.46


def test_transfer_function_phase_convention_for_a_delay():
    dt, delay = 0.1, 0.8
    x = np.random.default_rng(5).standard_normal(50_000)
    shift = int(round(delay / dt))
    tf = analysis.transfer_function(x[:-shift], x[shift:], dt, segment_duration=100.0)
    # y(t) = x(t + 0.8 s) leads x by 0.8 s: phase +2πfτ (positive = y leads).  The
    # noise-free estimate has γ² ≈ 1 - 0.8/100 (segment misalignment): within 2 %.
    assert tf.phase == pytest.approx(2 * math.pi * tf.frequency * delay, abs=0.02)
    assert tf.magnitude == pytest.approx(np.ones(len(tf.frequency)), abs=0.02)
    lagged = analysis.transfer_function(x[shift:], x[:-shift], dt)
    assert np.all(lagged.phase < 0)  # y lags x: negative phase


def test_natural_frequency_from_the_90_degree_phase_crossing():
    tf, system = resonator_estimate(0.17, 0.1, noise=0.2, seed=7)
    found = analysis.natural_frequencies_from_phase(tf.frequency, tf.phase)
    exact = brentq(lambda f: np.angle(signal.freqz(*system, worN=[f], fs=2.0)[1][0])
                   + math.pi / 2, 0.1, 0.25)
    assert found == pytest.approx([exact], abs=0.0025)  # one bin (1/400 Hz)


def test_phase_crossings_of_known_phase_curves():
    f = np.linspace(0.0, 4.0, 401)
    falling = -math.pi * f  # -90° at 0.5 Hz, -270° at 1.5 Hz, …
    np.testing.assert_allclose(analysis.natural_frequencies_from_phase(f, falling),
                               [0.5, 1.5, 2.5, 3.5], atol=1e-12)
    flat = np.full(401, -0.3)
    assert analysis.natural_frequencies_from_phase(f, flat).size == 0


# ---------------------------------------------------------------------------------------
# Snap loads and echoes
# ---------------------------------------------------------------------------------------

WIDTH = 0.01  # s, rise time scale of each strain-wave front


def step(t):
    return 0.5 * (1.0 + np.tanh(t / WIDTH))


def snap_tension(t, slack_start, slack_end):
    """Static tension that ramps to zero in 1 s, stays slack, then snaps: a front at
    slack_end and echoes every round trip, levels S + S (-0.75)^k after the k-th."""
    tension = np.full_like(t, STATIC)
    down = (t >= slack_start - 1.0) & (t < slack_start)
    tension[down] = STATIC * (slack_start - t[down])
    window = (t >= slack_start) & (t < slack_end + 20.0)
    levels = STATIC + STATIC * (-0.75) ** np.arange(40)
    jumps = np.diff(np.concatenate([[0.0], levels]))
    tension[window] = sum(j * step(t[window] - slack_end - k * ROUND_TRIP)
                          for k, j in enumerate(jumps))
    return tension


def gentle_tension(t, slack_start, slack_end):
    """Slack, then a wave-like re-tension over 2 s (0.5 S/s): not a snap."""
    tension = np.full_like(t, STATIC)
    down = (t >= slack_start - 1.0) & (t < slack_start)
    tension[down] = STATIC * (slack_start - t[down])
    tension[(t >= slack_start) & (t < slack_end)] = 0.0
    up = (t >= slack_end) & (t < slack_end + 2.0)
    tension[up] = STATIC * (t[up] - slack_end) / 2.0
    return tension


def tension_record(dt=0.005, noise=0.002):
    t = np.arange(0.0, 150.0, dt)
    events = [snap_tension(t, 20.0, 21.0), gentle_tension(t, 60.0, 60.6),
              snap_tension(t, 100.0, 101.3)]
    tension = STATIC + sum(event - STATIC for event in events)  # they do not overlap
    rng = np.random.default_rng(11)
    return t, tension + noise * STATIC * rng.standard_normal(len(t))


def test_snap_load_detection_on_a_synthetic_record():
    t, tension = tension_record()
    events = analysis.detect_snap_loads(t, tension, static_tension=STATIC)
    assert len(events) == 2  # the gentle re-tension at 60 s is not a snap
    for event, (start, end) in zip(events, [(20.0, 21.0), (100.0, 101.3)]):
        # The 1 s ramp crosses 1 % of S at start - 0.01 s; noise (0.2 % S) moves that by
        # < 2 samples.  The tanh front (to 2 S) is below 1 % of S until end - 2.65 WIDTH.
        assert event.slack_start == pytest.approx(start - 0.01, abs=0.011)
        assert event.slack_end == pytest.approx(end - 2.65 * WIDTH, abs=0.011)
        assert event.retension_time == pytest.approx(end, abs=2 * WIDTH)
        assert event.rise_rate > 5 * STATIC
        # The first level, 2 S, holds for one round trip; noise peaks add ≤ 4 σ.
        assert end < event.peak_time < end + ROUND_TRIP
        assert event.peak_tension == pytest.approx(2 * STATIC, abs=4 * 0.002 * STATIC)


def test_snap_detection_ignores_open_slack_and_noise_flicker():
    t, tension = tension_record(noise=0.006)  # noise crosses the 1 % threshold often
    events = analysis.detect_snap_loads(t, tension, static_tension=STATIC)
    assert [round(e.retension_time) for e in events] == [21, 101]
    slack_to_end = np.where(t < 140.0, tension, 0.0)  # record ends slack
    assert len(analysis.detect_snap_loads(t, slack_to_end, static_tension=STATIC)) == 2
    with pytest.raises(ValueError):
        analysis.detect_snap_loads(t, tension, threshold=0.5 * STATIC, static_tension=STATIC)


def test_echo_spacing_gives_the_strain_wave_speed():
    t, tension = tension_record()
    event = analysis.detect_snap_loads(t, tension, static_tension=STATIC)[0]
    times = analysis.echo_times(t, tension, event.slack_end, event.slack_end + 7.0,
                                min_separation=ROUND_TRIP / 2)
    # Front k has 0.875·0.75^(k-1) the size of the first: above the default 0.3 for
    # k ≤ 4 (0.37), below it from k = 5 (0.28): the first front and four echoes.
    assert len(times) == 5
    # Parabolic vertex of the sampled sech² rate: 1e-4 s noise-free; allow 1 ms.
    np.testing.assert_allclose(times - 21.0, ROUND_TRIP * np.arange(5), atol=1e-3)
    c = calibration.wave_speed_from_echoes(times, LENGTH)
    assert c.contains(WAVE_SPEED)
    assert c.value == pytest.approx(WAVE_SPEED, rel=0.002)


# ---------------------------------------------------------------------------------------
# Model versus measured
# ---------------------------------------------------------------------------------------

def test_comparison_statistics_on_different_grids():
    rng = np.random.default_rng(9)
    t_measured = np.arange(0.0, 2000.0, 0.1)
    measured = np.sin(2 * math.pi * 0.15 * t_measured) + 0.5 * np.sin(0.7 * t_measured)
    t_model = np.arange(3.0, 2100.0, 0.05)
    error = 0.1
    model = (np.sin(2 * math.pi * 0.15 * t_model) + 0.5 * np.sin(0.7 * t_model)
             + error * rng.standard_normal(len(t_model)))
    result = analysis.compare_records(t_model, model, t_measured, measured)
    # Interpolating white noise halfway between samples lowers its s.d. (to 0.71 σ at
    # mid-points; the grids interleave every other point): between 0.8σ and σ.
    assert 0.8 * error < result.sigma_diff < 1.02 * error
    assert result.rms_measured == pytest.approx(math.sqrt(0.5 + 0.125), rel=0.01)
    assert result.ratio == pytest.approx(result.sigma_diff / result.rms_measured)
    assert result.n_samples == pytest.approx((2000.0 - 0.1 - 3.0) / 0.1, abs=2)


def test_comparison_alignment_removes_a_timing_offset():
    t = np.arange(0.0, 1000.0, 0.1)
    rng = np.random.default_rng(10)
    measured = signal.lfilter(*resonator(dt=0.1), rng.standard_normal(len(t)))
    lag = 0.37  # the model lags the measurement
    model = np.interp(t - lag, t, measured)
    plain = analysis.compare_records(t, model, t, measured)
    aligned = analysis.compare_records(t, model, t, measured, max_lag=2.0)
    assert aligned.lag == pytest.approx(lag, abs=0.01)  # sub-sample (dt = 0.1 s)
    assert aligned.sigma_diff < 0.1 * plain.sigma_diff
    assert analysis.estimate_lag(measured, model, 0.1, 2.0) == pytest.approx(lag, abs=0.01)
    assert analysis.estimate_lag(model, measured, 0.1, 2.0) == pytest.approx(-lag, abs=0.01)

"""Tests of harness.inputs.signals: readers, integration/differentiation, synthetic seas."""

import math
from pathlib import Path

import numpy as np
import pytest

from harness.inputs import signals
from harness.inputs.signals import RAOTable, ShipMotion, SignalFileError, read_record

OMEGA = 2.0 * math.pi * 0.15  # rad/s, the paper's excitation peak


def write(path: Path, lines: list[str]) -> Path:
    path.write_text("\n".join(lines) + "\n")
    return path


def sine_rows(values, times, sep=","):
    return [f"{t:.6f}{sep}{v:.9f}" for t, v in zip(times, values)]


def unit_rao(f):
    return np.ones(len(f))


# ---------------------------------------------------------------------------------------
# Readers: good files
# ---------------------------------------------------------------------------------------

def test_csv_heave_record_with_units(tmp_path):
    t = np.arange(0.0, 200.0, 0.1)
    z = 1.5 * np.sin(OMEGA * t + 0.3)
    path = write(tmp_path / "ship.csv", ["time [s], heave [m]"] + sine_rows(z, t))
    motion = read_record(path)
    assert motion.dt == pytest.approx(0.1, rel=1e-9)
    np.testing.assert_allclose(motion.heave, z, atol=1e-8)
    # Quintic spline derivatives of a sine sampled 67 times a period: errors ~1e-6 of the
    # amplitude (measured 3e-7 and 2e-5); 1e-4 leaves margin for the 9-digit file values.
    np.testing.assert_allclose(motion.velocity, 1.5 * OMEGA * np.cos(OMEGA * t + 0.3),
                               atol=1e-4 * 1.5 * OMEGA)
    np.testing.assert_allclose(motion.acceleration, -OMEGA**2 * z,
                               atol=1e-4 * 1.5 * OMEGA**2)


@pytest.mark.parametrize("header, scale", [("t(s) heave(cm)", 1e-2), ("t(s) z(mm)", 1e-3),
                                           ("time [s] heave [m]", 1.0)])
def test_whitespace_heave_units_are_converted(tmp_path, header, scale):
    t = np.arange(0.0, 30.0, 0.1)
    raw = 100.0 * np.sin(OMEGA * t)
    path = write(tmp_path / "ship.txt", ["# sheave record", "", header]
                 + sine_rows(raw, t, sep="  "))
    motion = read_record(path)
    # The file holds the values to 9 decimals; the conversion itself is exact.
    np.testing.assert_allclose(motion.heave, scale * np.round(raw, 9), rtol=1e-12,
                               atol=1e-15)


@pytest.mark.parametrize("header, scale", [("t(s) acc(m/s2)", 1.0), ("t(s) acc(m/s^2)", 1.0),
                                           ("time [s] accel [g]", signals.STANDARD_GRAVITY)])
def test_whitespace_acceleration_record_integrates_to_heave(tmp_path, header, scale):
    t = np.arange(0.0, 600.0, 0.1)
    heave = 1.2 * np.sin(OMEGA * t + 1.0)
    path = write(tmp_path / "acc.dat", [header] + sine_rows(-OMEGA**2 * heave / scale, t,
                                                            sep=" "))
    motion = read_record(path)
    np.testing.assert_allclose(motion.acceleration, -OMEGA**2 * heave, atol=1e-8)
    interior = (t > 75.0) & (t < 525.0)  # 3/f_c from each end, see integrate_acceleration
    # In the interior the high-pass gain at 0.15 Hz is 1 - 2e-5; 1 % is the promise.
    assert np.max(np.abs(motion.heave - heave)[interior]) < 0.01 * 1.2


def test_headerless_record_with_keyword_options_and_down_convention(tmp_path):
    t = np.arange(0.0, 30.0, 0.05)
    z_down = 0.8 * np.sin(OMEGA * t)
    rows = [f"{v:.9f} 17.0 {ti:.4f}" for ti, v in zip(t, z_down)]
    path = write(tmp_path / "raw.txt", rows)
    motion = read_record(path, time_column=2, column=0, kind="heave", unit="m",
                         positive="down")
    np.testing.assert_allclose(motion.heave, -z_down, atol=1e-8)


def test_columns_picked_by_name_with_unit_option_and_extra_columns(tmp_path):
    t = np.arange(0.0, 30.0, 0.1)
    z = np.sin(OMEGA * t)
    rows = [f'{ti:.3f},"{10 + ti:.1f}",{1000 * v:.6f}' for ti, v in zip(t, z)]
    path = write(tmp_path / "log.csv", ["Time,Water temperature [degC],Heave"] + rows)
    motion = read_record(path, column="heave", unit="mm")
    np.testing.assert_allclose(motion.heave, z, atol=1e-9)


def test_irregular_sampling_is_resampled_linearly(tmp_path):
    rng = np.random.default_rng(4)
    t = np.cumsum(rng.uniform(0.05, 0.15, 2000))
    z = np.sin(OMEGA * t)
    path = write(tmp_path / "jitter.csv", ["time [s],heave [m]"] + sine_rows(z, t))
    motion = read_record(path)
    assert motion.dt == pytest.approx(np.median(np.diff(np.round(t, 6))), rel=1e-9)
    assert motion.time[0] == pytest.approx(t[0], abs=1e-6)
    # Linear interpolation error ≤ (ω h)²/8 of the amplitude for steps h ≤ 0.15 s.
    assert np.max(np.abs(motion.heave - np.sin(OMEGA * motion.time))) < (OMEGA * 0.15)**2 / 8
    resampled = read_record(path, dt=0.2)
    assert resampled.dt == pytest.approx(0.2, rel=1e-9)


def test_to_csv_round_trip_and_atomic_replace(tmp_path, monkeypatch):
    motion = signals.regular_wave(1.0, 8.0, 40.0, 0.05, phase=0.2)
    path = tmp_path / "motion.csv"
    path.write_text("old content\n")
    motion.to_csv(path)
    back = read_record(path, kind="heave")
    np.testing.assert_allclose(back.heave, motion.heave, atol=1e-10)
    np.testing.assert_allclose(back.time, motion.time, atol=1e-10)
    assert [p.name for p in tmp_path.iterdir()] == ["motion.csv"]

    def fail(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(signals.np, "savetxt", fail)
    with pytest.raises(OSError, match="disk full"):
        motion.scaled(2.0).to_csv(path)
    assert [p.name for p in tmp_path.iterdir()] == ["motion.csv"]  # no temp file left
    np.testing.assert_allclose(read_record(path, kind="heave").heave, motion.heave,
                               atol=1e-10)  # the old file is intact


# ---------------------------------------------------------------------------------------
# Readers: bad files — the message names the file, the line and the problem
# ---------------------------------------------------------------------------------------

def good_rows(n=40, dt=0.1):
    return [f"{k * dt:.3f},{math.sin(OMEGA * k * dt):.6f}" for k in range(n)]


def replace_row(rows, index, text):
    return rows[:index] + [text] + rows[index + 1:]


HEADER = "time [s],heave [m]"
BAD_FILES = {
    # name: (lines, options, 1-based line of the problem, words of the problem)
    "gap": ([HEADER] + good_rows()[:20] + [f"{k * 0.1 + 5:.3f},0.1" for k in range(20, 40)],
            {}, 22, "gap"),
    "decreasing": ([HEADER] + replace_row(good_rows(), 10, "0.5,0.0"), {}, 12,
                   "non-monotonic"),
    "repeated": ([HEADER] + replace_row(good_rows(), 10, "0.900,0.0"), {}, 12, "repeated"),
    "nan": ([HEADER] + replace_row(good_rows(), 7, "0.700,nan"), {}, 9, "non-finite"),
    "inf": ([HEADER] + replace_row(good_rows(), 7, "0.700,-inf"), {}, 9, "non-finite"),
    "unparsable": ([HEADER] + replace_row(good_rows(), 30, "3.000,1.2.3"), {}, 32,
                   "unparsable"),
    "unknown unit": (["# comment", "time [s],heave [ft]"] + good_rows(), {}, 2,
                     "unknown heave unit 'ft'"),
    "no data column": (["time [s],temperature [degC]"] + good_rows(), {}, 1,
                       "missing column"),
    "no time column": (["clock,heave [m]"] + good_rows(), {}, 1, "no time column"),
    "short row": ([HEADER] + replace_row(good_rows(), 15, "1.500"), {}, 17,
                  "missing column"),
    "named column absent": ([HEADER] + good_rows(), {"column": "surge"}, 1,
                            "missing column"),
    "too few samples": ([HEADER] + good_rows(5), {}, 6, "too few samples"),
    "ambiguous": (["time [s],heave [m],acc [m/s2]"] + [r + ",0.0" for r in good_rows()],
                  {}, 1, "ambiguous"),
    "no kind": (good_rows(), {}, 1, "give kind="),
    "no unit": (["time,heave"] + good_rows(), {}, 1, "no unit"),
    "unit conflict": ([HEADER] + good_rows(), {"unit": "cm"}, 1, "was given"),
    "kind conflict": ([HEADER] + good_rows(), {"column": "heave", "kind": "acceleration"},
                      1, "kind="),
    "no column of the kind": ([HEADER] + good_rows(), {"kind": "acceleration"}, 1,
                              "no acceleration column"),
    "too short to integrate": (["time [s],acc [m/s2]"] + good_rows(200), {}, 201,
                               "shorter than"),
    "empty": (["# nothing here"], {}, 1, "no data"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_files_are_rejected_with_file_line_and_problem(tmp_path, case):
    lines, options, line, words = BAD_FILES[case]
    path = write(tmp_path / f"bad_{case.replace(' ', '_')}.csv", lines)
    with pytest.raises(SignalFileError) as caught:
        read_record(path, **options)
    message = str(caught.value)
    assert path.name in message
    assert f"line {line}:" in message
    assert words in message
    assert caught.value.line == line
    assert isinstance(caught.value, ValueError)


def test_bad_options_raise_value_error(tmp_path):
    path = write(tmp_path / "ok.csv", [HEADER] + good_rows())
    for options in ({"kind": "velocity"}, {"positive": "sideways"}, {"gap_factor": 0.5},
                    {"delimiter": ";"}, {"column": -1}):
        with pytest.raises(ValueError):
            read_record(path, **options)


# ---------------------------------------------------------------------------------------
# Integration and differentiation
# ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("frequency", [0.1, 0.15, 0.25])
def test_integration_of_wave_band_sine_amplitude_and_phase(frequency):
    dt, phase, amplitude = 0.1, 0.7, 2.0
    t = np.arange(0.0, 1000.0, dt)
    omega = 2.0 * math.pi * frequency
    # Sensor bias and a slow drift that naive double integration would turn into
    # 5e3 m and 10 m of heave.
    drift = 0.01 + 0.01 * np.sin(2.0 * math.pi * 0.005 * t)
    velocity, heave = signals.integrate_acceleration(
        -amplitude * omega**2 * np.sin(omega * t + phase) + drift, dt)
    interior = (t > 75.0) & (t < 925.0)
    basis = np.column_stack([np.sin(omega * t), np.cos(omega * t)])[interior]
    (s, c), *_ = np.linalg.lstsq(basis, heave[interior], rcond=None)
    # The high-pass gain is 0.9993 at 0.1 Hz and closer to 1 above: 1 % and 0.01 rad
    # are the documented promise with margin.
    assert math.hypot(s, c) == pytest.approx(amplitude, rel=0.01)
    assert math.atan2(c, s) == pytest.approx(phase, abs=0.01)
    assert np.max(np.abs(velocity - amplitude * omega * np.cos(omega * t + phase))[interior]) \
        < 0.01 * amplitude * omega


def test_integration_rejects_records_too_short_for_the_high_pass():
    with pytest.raises(ValueError, match="shorter than"):
        signals.integrate_acceleration(np.zeros(1000), 0.1)  # 100 s < 6/0.04 s
    with pytest.raises(ValueError, match="Nyquist"):
        signals.integrate_acceleration(np.zeros(1000), 0.1, highpass_hz=6.0)


def test_heave_differentiation_consistent_with_integration():
    """Integrating a differentiated irregular heave gives the heave back (interior)."""
    motion = signals.irregular_sea(2.0, 9.0, 1200.0, 0.1, seed=8, rao=unit_rao)
    velocity, acceleration = signals.differentiate_heave(motion.heave, motion.dt)
    # Exact derivatives are in the ShipMotion; the spline's worst error is 0.35 % of the
    # acceleration rms (components up to 0.64 Hz sampled 15 times a period): allow 1 %.
    assert np.max(np.abs(acceleration - motion.acceleration)) < \
        0.01 * np.std(motion.acceleration)
    assert np.max(np.abs(velocity - motion.velocity)) < 1e-3 * np.std(motion.velocity)
    _, heave = signals.integrate_acceleration(acceleration, motion.dt)
    interior = slice(750, -750)
    assert np.std((heave - motion.heave)[interior]) < 0.01 * np.std(motion.heave)


# ---------------------------------------------------------------------------------------
# Synthetic signals
# ---------------------------------------------------------------------------------------

def test_jonswap_spectrum_against_closed_forms():
    """γ = 1 is the Pierson–Moskowitz spectrum, whose normalisation is analytic:
    ∫₀^∞ f⁻⁵ exp(−5/4 (f_p/f)⁴) df = 1/(5 f_p⁴), so S = (5/16) Hs² f_p⁴ f⁻⁵ exp(−5/4 (f_p/f)⁴)
    exactly; the code normalises numerically (trapezoid on f_p/1000 steps up to 30 f_p
    plus the f⁻⁵ tail), whose error for this smooth, flat-ended integrand is far below
    1e-6, the tolerance.
    For γ > 1: the code's S is checked to be the DNV-RP-C205 shape
    f⁻⁵ exp(−5/4 (f_p/f)⁴) γ^exp(−(f − f_p)²/(2σ²f_p²)) (σ 0.07 below f_p, 0.09 above) times
    one constant (to 1e-12), and that constant gives 4·sqrt(m0) = Hs to 1e-6, the shape's
    area taken by scipy's adaptive quadrature (a different rule, f_p as a breakpoint,
    own error < 1e-10; the f⁻⁵ tail beyond 40 f_p analytic); the maximum is at f_p (both
    factors peak there) to the 1e-5 Hz grid."""
    from scipy.integrate import quad
    hs, tp = 3.0, 10.0
    fp = 1.0 / tp
    f = np.linspace(0.04, 1.0, 2000)      # below 0.04 Hz both underflow to 0
    pm = 5.0 / 16.0 * hs**2 * fp**4 * f**-5 * np.exp(-1.25 * (fp / f) ** 4)
    np.testing.assert_allclose(signals.jonswap_spectrum(f, hs, tp, 1.0), pm, rtol=1e-6)
    fine = np.arange(0.05, 0.2, 1e-5)
    for gamma in (1.0, 2.2, 3.3, 7.0):
        def shape(x):
            sigma = np.where(x <= fp, 0.07, 0.09)
            return x**-5 * np.exp(-1.25 * (fp / x) ** 4) * gamma ** np.exp(-(x - fp) ** 2 / (2 * sigma**2 * fp**2))
        constant = signals.jonswap_spectrum(f, hs, tp, gamma) / shape(f)
        np.testing.assert_allclose(constant, constant[0], rtol=1e-12)
        area = sum(quad(shape, a, b, epsabs=0.0, epsrel=1e-11, limit=200)[0]
                   for a, b in ((1e-3, fp), (fp, 3 * fp), (3 * fp, 40 * fp))) + 0.25 * (40 * fp) ** -4
        assert 4.0 * math.sqrt(constant[0] * area) == pytest.approx(hs, rel=1e-6), gamma
        assert fine[np.argmax(signals.jonswap_spectrum(fine, hs, tp, gamma))] == pytest.approx(fp, abs=1e-5)


def test_irregular_sea_hs_from_the_spectrum_of_long_records():
    """Hs = 4·sqrt(m0) of a realisation, m0 the area of its Welch spectrum (200 s
    segments), against the sea's Hs (3 m; the floor drops < 0.1 % of the variance) within
    the sampling variability of m0 for a Gaussian sea: m0_est/m0 ~ χ²_ν/ν with the
    equivalent degrees of freedom of a mean square over a record of length T,
    ν = 2 T (∫S df)²/∫S² df (Bendat & Piersol; the same for the random-amplitude synthesis,
    whose FFT components each carry χ²₂), T taken one segment short for Welch's tapered
    ends. Here ν ≈ 2600 (m0 to ±2.8 %, Hs ±1.4 %, one σ). Each of 6 seeds within its
    two-sided 0.1 % χ² band (a correct generator fails it with probability 0.6 %), their
    pooled m0 (χ²_{6ν}) too; and the spectrum peaks at 1/Tp (JONSWAP peak half-width
    0.007 Hz; resolution 0.005 Hz)."""
    from scipy.stats import chi2
    from harness.analyses.analysis import welch_spectrum
    hs, tp, duration, dt, segment = 3.0, 10.0, 20000.0, 0.5, 200.0
    f = np.linspace(1e-4, 1.0 / (2 * dt), 200001)
    density = signals.jonswap_spectrum(f, hs, tp)
    nu = 2.0 * (duration - segment) * np.trapezoid(density, f) ** 2 / np.trapezoid(density ** 2, f)
    low, high = chi2.ppf([5e-4, 1.0 - 5e-4], nu) / nu
    m0 = hs**2 / 16.0
    estimates = []
    for seed in range(6):
        spectrum = welch_spectrum(signals.irregular_sea(hs, tp, duration, dt, seed=seed, rao=unit_rao).heave, dt,
                                  segment_duration=segment)
        estimates.append(np.sum(spectrum.density) * (spectrum.frequency[1] - spectrum.frequency[0]) / m0)
        assert spectrum.frequency[np.argmax(spectrum.density)] == pytest.approx(1 / tp, abs=0.01)
    estimates = np.array(estimates)
    print(f"ν = {nu:.0f}; m0 band [{low:.4f}, {high:.4f}]; m0/m0_sea per seed {np.round(estimates, 4)}; "
          f"Hs/Hs_sea {np.round(np.sqrt(estimates), 4)}")
    assert np.all((low < estimates) & (estimates < high)), estimates
    pooled_low, pooled_high = chi2.ppf([5e-4, 1.0 - 5e-4], 6 * nu) / (6 * nu)
    assert pooled_low < estimates.mean() < pooled_high


def test_realisations_are_reproducible_and_consistent():
    a = signals.irregular_sea(2.0, 8.0, 600.0, 0.05, seed=42)
    b = signals.irregular_sea(2.0, 8.0, 600.0, 0.05, seed=np.random.default_rng(42))
    c = signals.irregular_sea(2.0, 8.0, 600.0, 0.05, seed=43)
    np.testing.assert_array_equal(a.heave, b.heave)
    assert np.max(np.abs(a.heave - c.heave)) > 0.1
    # Central differences at dt = 0.05 s are within (ωdt)²/6 < 2e-3 relative for the
    # energetic components (f < 0.64 Hz).
    rms = np.std(a.velocity)
    assert np.max(np.abs(np.gradient(a.heave, a.dt) - a.velocity)[1:-1]) < 2e-3 * 4 * rms
    assert np.max(np.abs(np.gradient(a.velocity, a.dt) - a.acceleration)[1:-1]) < \
        2e-3 * 4 * np.std(a.acceleration)


def test_default_vessel_rao_shape():
    f = np.array([1 / 30, 1 / 8, 0.1, 0.15, 0.2, 0.25, 0.4])
    rao = signals.research_vessel_rao(f)
    k = (2 * math.pi * f) ** 2 / signals.STANDARD_GRAVITY
    heave_part = np.abs(rao) / np.abs(1 + 1j * k * signals.VESSEL_SHEAVE_ARM_M)
    assert abs(rao[0]) == pytest.approx(1.0, abs=0.03)  # follows long waves
    assert heave_part[1] == pytest.approx(0.3, abs=0.005)  # documented 0.3 at 8 s
    assert np.all(np.diff(np.abs(rao[2:])) < 0)  # falls through the wave band
    assert np.all(np.abs(rao) > heave_part)  # pitch at the stern adds


def test_rao_table_units_phase_and_range():
    f_hz = np.linspace(0.03, 1.0, 50)
    magnitude = np.linspace(1.0, 0.1, 50)
    in_hz = RAOTable(f_hz, magnitude, np.full(50, 30.0))
    in_rad = RAOTable(2 * math.pi * f_hz, magnitude, np.full(50, math.pi / 6),
                      frequency_unit="rad/s", phase_unit="rad")
    probe = np.array([0.05, 0.1234, 0.9])
    np.testing.assert_allclose(in_hz(probe), in_rad(probe), rtol=1e-12)
    np.testing.assert_allclose(np.angle(in_hz(probe)), math.pi / 6, rtol=1e-12)
    with pytest.raises(ValueError, match="covers"):
        in_hz(np.array([1.5]))
    with pytest.raises(ValueError):
        RAOTable(f_hz[::-1], magnitude)


def test_irregular_sea_through_table_rao():
    f = np.linspace(0.05, 0.7, 20)  # covers the energetic band 0.057-0.64 Hz of Tp = 10 s
    base = signals.irregular_sea(2.0, 10.0, 900.0, 0.25, seed=5, rao=RAOTable(f, np.ones(20)))
    double = signals.irregular_sea(2.0, 10.0, 900.0, 0.25, seed=5,
                                   rao=RAOTable(f, np.full(20, 2.0)))
    flipped = signals.irregular_sea(2.0, 10.0, 900.0, 0.25, seed=5,
                                    rao=RAOTable(f, np.ones(20), np.full(20, 180.0)))
    np.testing.assert_allclose(double.heave, 2.0 * base.heave, atol=1e-12)
    np.testing.assert_allclose(flipped.heave, -base.heave, atol=1e-12)
    with pytest.raises(ValueError, match="covers"):
        signals.irregular_sea(2.0, 10.0, 900.0, 0.25, seed=5,
                              rao=RAOTable(np.linspace(0.12, 0.7, 5), np.ones(5)))


def test_band_limited_noise_spectrum_and_rms():
    f_low, f_high, dt = 0.05, 0.5, 0.2
    motion = signals.band_limited_noise(0.5, f_low, f_high, 4000.0, dt, seed=1)
    power = np.abs(np.fft.rfft(motion.heave)) ** 2
    f = np.fft.rfftfreq(len(motion.heave), dt)
    inside = (f >= f_low) & (f <= f_high)
    assert power[~inside].sum() < 1e-20 * power.sum()  # nothing outside the band
    # ~1800 equal components: relative s.d. of the rms is 0.5/sqrt(1800) = 1.2 %.
    assert np.std(motion.heave) == pytest.approx(0.5, rel=4 * 0.5 / math.sqrt(inside.sum()))


def test_chirp_sweeps_its_band_with_exact_derivatives():
    from harness.analyses.analysis import welch_spectrum
    motion = signals.chirp(0.5, 0.05, 0.5, 2000.0, 0.02)
    spectrum = welch_spectrum(motion.heave, motion.dt, segment_duration=100.0)
    band = (spectrum.frequency >= 0.04) & (spectrum.frequency <= 0.51)
    assert spectrum.density[band].sum() > 0.99 * spectrum.density.sum()
    assert motion.heave[0] == 0.0
    # Central differences: (ωdt)²/6 = 1.6e-4 relative at 0.5 Hz, dt = 0.02 s.
    assert np.max(np.abs(np.gradient(motion.heave, motion.dt) - motion.velocity)[1:-1]) \
        < 1e-3 * np.max(np.abs(motion.velocity))
    assert np.max(np.abs(np.gradient(motion.velocity, motion.dt)
                         - motion.acceleration)[1:-1]) \
        < 1e-3 * np.max(np.abs(motion.acceleration))


def test_regular_wave_and_ramp_in():
    motion = signals.regular_wave(1.5, 7.0, 300.0, 0.01, phase=1.0)
    assert motion.significant_height == pytest.approx(4 * 1.5 / math.sqrt(2), rel=2e-3)
    ramped = signals.ramp_in(motion, 30.0)
    assert ramped.heave[0] == ramped.velocity[0] == ramped.acceleration[0] == 0.0
    after = motion.time >= 30.0
    np.testing.assert_array_equal(ramped.heave[after], motion.heave[after])
    # The product-rule derivatives agree with central differences (O(dt²) ≈ 1e-5 of the
    # amplitudes; 1e-3 m/s, m/s² would catch a wrong term or a kink at the ramp's end).
    assert np.max(np.abs(np.gradient(ramped.heave, 0.01) - ramped.velocity)[1:-1]) < 1e-3
    assert np.max(np.abs(np.gradient(ramped.velocity, 0.01)
                         - ramped.acceleration)[1:-1]) < 1e-3


def test_scale_to_hs_and_rms():
    motion = signals.irregular_sea(2.0, 8.0, 1000.0, 0.1, seed=3)
    to_hs = signals.scale_to(motion, hs=3.5)
    assert to_hs.significant_height == pytest.approx(3.5, rel=1e-12)
    assert signals.scale_to(motion, rms=0.4).heave.std() == pytest.approx(0.4, rel=1e-12)
    factor = 3.5 / motion.significant_height
    np.testing.assert_allclose(to_hs.acceleration, factor * motion.acceleration, rtol=1e-12)
    with pytest.raises(ValueError):
        signals.scale_to(motion, hs=1.0, rms=1.0)
    with pytest.raises(ValueError):
        signals.scale_to(motion)


def test_ship_motion_rejects_bad_arrays():
    t = np.arange(10) * 0.1
    z = np.zeros(10)
    with pytest.raises(ValueError, match="uniformly"):
        ShipMotion(t ** 1.5, z, z, z)
    with pytest.raises(ValueError, match="length"):
        ShipMotion(t, z[:-1], z, z)
    with pytest.raises(ValueError, match="finite"):
        ShipMotion(t, np.full(10, np.nan), z, z)
    with pytest.raises(ValueError, match="increase"):
        ShipMotion(t[::-1], z, z, z)

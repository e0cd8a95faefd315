"""Tests of rail_exudyn.track: geometry against analytic curves, irregularity spectra, the
TOML format, validation and overrides."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import integrate, signal, special, stats

from rail_exudyn.errors import TrackConfigError
from rail_exudyn.track import (SPECTRA, Irregularities, Segment, Track, generate_irregularity,
                               load_track, spectrum_psd, straight_track, track_from_dict)

TRACKS = Path(__file__).resolve().parents[1] / "tracks"
SHIPPED = ["seed004_route.toml", "fra5_tangent_1km.toml", "curve_3000.toml",
           "curve_cant_deficiency.toml"]
COMPONENTS = ("alignment", "profile", "cross_level", "gauge")

# The spec asks for 1e-6 m anywhere; the tables are built for 1e-8 m per cell, so 1e-6 m is
# a bound with a wide margin, not a tuned value.
POS_TOL = 1e-6


def make_track(segments, b=0.75, irregularities=None):
    return Track(name="test", source="<test>", gauge=1.435, rail_half_distance=b,
                 segments=tuple(segments), irregularities=irregularities)


def seed004():
    return load_track(TRACKS / "seed004_route.toml")


# ---------------------------------------------------------------------------------------
# shipped files
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("fname", SHIPPED)
def test_shipped_file_loads(fname):
    track = load_track(TRACKS / fname)
    assert isinstance(track, Track)
    assert track.source == str(TRACKS / fname)
    assert track.length > 0.0
    assert "\n" not in repr(track) and track.name in repr(track)
    with pytest.raises(dataclasses.FrozenInstanceError):
        track.name = "x"
    assert dataclasses.replace(track, name="variant").name == "variant"


def test_seed004_route():
    """Seed 004 route (reference assessment-and-track.md): 500 + 400 + 600 + 300 m, plus the
    100 m run-out tangent; R = 350 m with 150 mm cant, chosen as a RIGHT-hand curve."""
    track = seed004()
    assert [sg.kind for sg in track.segments] == ["tangent", "transition", "curve",
                                                  "transition", "tangent"]
    assert sum(sg.length for sg in track.segments[:4]) == 1800.0
    assert track.length == 1900.0
    assert track.rail_half_distance == 0.75
    curve = track.segments[2]
    assert (curve.radius, curve.direction, curve.cant) == (350.0, "right", 0.15)
    for s in (900.0, 1200.0, 1499.0):
        _, _, _, kappa, phi, rate = track.frame(s)
        assert kappa == pytest.approx(-1.0 / 350.0, rel=1e-14)       # right: negative
        # right curve: the outer rail is the LEFT one -> positive cant angle
        assert phi == pytest.approx(math.asin(0.15 / 1.5), rel=1e-14)
        assert phi > 0.0 and rate == 0.0
    assert track.cant_array(np.array([1200.0]))[0] == pytest.approx(0.15, rel=1e-14)
    # transitions: from / to the neighbours' values
    t1, t2 = track.segments[1], track.segments[3]
    assert (t1.curvature_start, t1.curvature_end) == (0.0, -1.0 / 350.0)
    assert (t1.superelevation_start, t1.superelevation_end) == (0.0, 0.15)
    assert (t2.curvature_start, t2.curvature_end) == (-1.0 / 350.0, 0.0)
    assert (t2.superelevation_start, t2.superelevation_end) == (0.15, 0.0)
    assert [sg.s_start for sg in track.segments] == [0.0, 500.0, 900.0, 1500.0, 1800.0]


def test_left_curve_cant_sign():
    """A left-hand curve has positive curvature and a NEGATIVE cant angle (outer = right)."""
    track = load_track(TRACKS / "curve_cant_deficiency.toml")
    _, _, _, kappa, phi, _ = track.frame(1000.0)
    assert kappa == pytest.approx(1.0 / 1000.0, rel=1e-14)
    assert phi == pytest.approx(-math.asin(0.10 / 1.5), rel=1e-14)
    # 30 s at 40 m/s fit in the full curve (the file's stated purpose)
    curve = track.segments[2]
    assert curve.length >= 30.0 * 40.0


def test_curve_3000_file():
    track = load_track(TRACKS / "curve_3000.toml")
    assert track.length == 1400.0
    _, _, _, kappa, phi, _ = track.frame(1000.0)
    assert kappa == pytest.approx(1.0 / 3000.0, rel=1e-14) and phi == 0.0


def test_fra5_file():
    track = load_track(TRACKS / "fra5_tangent_1km.toml")
    irr = track.irregularities
    assert (irr.spectrum, irr.seed, irr.wavelength_min, irr.wavelength_max) == \
        ("FRA5", 1, 1.0, 120.0)
    # gauge is left out on purpose (9.5 mm rms with the profile coefficient, see the file)
    assert irr.components == ("alignment", "profile", "cross_level")
    assert irr.fade_in == 50.0
    assert irr.periodic and irr.period >= track.length
    assert track.segments == (Segment("tangent", 1000.0, s_start=0.0, curvature_start=0.0,
                                      curvature_end=0.0, superelevation_start=0.0,
                                      superelevation_end=0.0),)


# ---------------------------------------------------------------------------------------
# geometry: analytic references
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("radius", [50.0, 350.0, 3000.0])
@pytest.mark.parametrize("direction", ["left", "right"])
def test_circle_exact(radius, direction):
    """A 90 deg circular arc: x = R sin(s/R), y = ±R (1 - cos(s/R)), heading = ±s/R."""
    sign = 1.0 if direction == "left" else -1.0
    quarter = 0.5 * math.pi * radius
    track = make_track([Segment("curve", quarter, radius, direction, 0.0)])
    x, y, heading, kappa, _, _ = track.frame(quarter)
    assert math.hypot(x - radius, y - sign * radius) < POS_TOL
    assert heading == pytest.approx(sign * 0.5 * math.pi, rel=1e-13)
    for s in np.linspace(0.0, quarter, 97):
        x, y, heading, kappa, _, _ = track.frame(float(s))
        ex, ey = radius * math.sin(s / radius), sign * radius * (1.0 - math.cos(s / radius))
        assert math.hypot(x - ex, y - ey) < POS_TOL
        assert heading == pytest.approx(sign * s / radius, abs=1e-13)
        assert kappa == sign / radius
    # beyond the end the last segment (the curve) continues: half a circle at 2 * quarter
    x, y, heading, _, _, _ = track.frame(2.0 * quarter)
    assert math.hypot(x, y - 2.0 * sign * radius) < POS_TOL
    assert heading == pytest.approx(sign * math.pi, rel=1e-13)


def test_clothoid_against_fresnel():
    """Tangent -> clothoid of length L to a left curve R with cant h: curvature and cant are
    linear in u = s - s0, heading = u^2 / (2 R L); the position is
    sqrt(pi R L) (C(z), S(z)), z = u / sqrt(pi R L) (scipy.special.fresnel)."""
    s0, length, radius, cant, b = 100.0, 400.0, 350.0, 0.15, 0.75
    track = make_track([Segment("tangent", s0), Segment("transition", length),
                        Segment("curve", 200.0, radius, "left", cant)], b=b)
    scale = math.sqrt(math.pi * radius * length)
    for u in np.linspace(0.0, length, 81):
        x, y, heading, kappa, phi, rate = track.frame(s0 + float(u))
        fs, fc = special.fresnel(u / scale)
        assert math.hypot(x - (s0 + scale * fc), y - scale * fs) < POS_TOL
        assert heading == pytest.approx(u * u / (2.0 * radius * length), abs=1e-13)
        assert kappa == pytest.approx(u / (radius * length), abs=1e-15)
        e = -cant * u / length                 # left curve: left rail LOWER (outer = right)
        assert phi == pytest.approx(math.asin(e / (2.0 * b)), abs=1e-14)
        if 0.0 < u < length:
            expected_rate = (-cant / length) / (2.0 * b * math.cos(phi))
            assert rate == pytest.approx(expected_rate, rel=1e-12)
    # endpoint explicitly
    x, y, _, _, _, _ = track.frame(s0 + length)
    fs, fc = special.fresnel(length / scale)
    assert math.hypot(x - (s0 + scale * fc), y - scale * fs) < POS_TOL


def test_cant_rate_is_derivative_of_cant_angle():
    track = seed004()
    for s in (520.0, 700.0, 880.0, 1600.0, 1790.0):
        ds = 1e-3
        numeric = (track.frame(s + ds)[4] - track.frame(s - ds)[4]) / (2.0 * ds)
        # central difference of a smooth function: error ~ phi''' ds^2 / 6, negligible
        assert track.frame(s)[5] == pytest.approx(numeric, rel=1e-7)


def _seed004_reference_heading(s):
    """Heading of the seed 004 route from its definition (independent of the module)."""
    kc = -1.0 / 350.0
    if s <= 500.0:
        return 0.0
    if s <= 900.0:
        u = s - 500.0
        return kc * u * u / 800.0
    th = kc * 200.0
    if s <= 1500.0:
        return th + kc * (s - 900.0)
    th += kc * 600.0
    if s <= 1800.0:
        u = s - 1500.0
        return th + kc * (u - u * u / 600.0)
    return th + kc * 150.0


def test_position_accurate_anywhere():
    """frame() against adaptive quadrature of (cos, sin)(heading) at random points."""
    track = seed004()
    joints = [0.0, 500.0, 900.0, 1500.0, 1800.0]
    rng = np.random.default_rng(5)
    for s in np.concatenate([rng.uniform(0.0, 1900.0, 60), [899.999, 900.0, 1500.0, 1900.0]]):
        s = float(s)
        x = y = 0.0
        a = 0.0
        for bnd in [j for j in joints if 0.0 < j < s] + [s]:
            x += integrate.quad(lambda q: math.cos(_seed004_reference_heading(q)), a, bnd,
                                epsabs=1e-12, epsrel=1e-13, limit=200)[0]
            y += integrate.quad(lambda q: math.sin(_seed004_reference_heading(q)), a, bnd,
                                epsabs=1e-12, epsrel=1e-13, limit=200)[0]
            a = bnd
        fx, fy, heading = track.frame(s)[:3]
        assert math.hypot(fx - x, fy - y) < POS_TOL
        assert heading == pytest.approx(_seed004_reference_heading(s), abs=1e-12)


def test_continuity_at_joints():
    track = seed004()
    eps = 1e-7
    for joint in (500.0, 900.0, 1500.0, 1800.0):
        before, after = track.frame(joint - eps), track.frame(joint + eps)
        assert math.hypot(after[0] - before[0], after[1] - before[1]) < 2 * eps + 1e-9
        for i in (2, 3, 4):      # heading, curvature, cant angle (transitions everywhere)
            assert after[i] == pytest.approx(before[i], abs=1e-9)
    # a dense walk over the whole route (crossing every table cell): steps of length ds
    s = np.linspace(-50.0, 1950.0, 200_001)
    x, y, heading, kappa, phi, _ = track.frames(s)
    step = np.hypot(np.diff(x), np.diff(y))
    # cell boundaries inside transitions may show the per-cell truncation error (<= 1e-8 m)
    assert_allclose(step, s[1] - s[0], rtol=0, atol=2e-8)
    assert np.max(np.abs(np.diff(heading))) < 0.01 * 1.01 / 350.0
    assert np.max(np.abs(np.diff(kappa))) < 1e-6 and np.max(np.abs(np.diff(phi))) < 1e-5


def test_abrupt_joint_without_transition():
    """Tangent straight into a curve: position and heading continuous, curvature jumps."""
    track = make_track([Segment("tangent", 10.0), Segment("curve", 50.0, 100.0, "right", 0.1)])
    before, after = track.frame(10.0 - 1e-9), track.frame(10.0)
    assert math.hypot(after[0] - before[0], after[1] - before[1]) < 1e-8
    assert after[2] == pytest.approx(before[2], abs=1e-9)
    assert (before[3], after[3]) == (0.0, -0.01)


def test_beyond_the_ends():
    track = seed004()
    x, y, heading, kappa, phi, rate = track.frame(-100.0)
    assert (x, y, heading, kappa, phi, rate) == (-100.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    end = track.frame(1900.0)
    far = track.frame(2000.0)
    assert math.hypot(far[0] - end[0] - 100.0 * math.cos(end[2]),
                      far[1] - end[1] - 100.0 * math.sin(end[2])) < 1e-9
    assert far[2:] == (end[2], 0.0, 0.0, 0.0)


@pytest.mark.parametrize("segments", [
    None,
    [Segment("curve", 30.0, 40.0, "left", 0.05), Segment("transition", 20.0),
     Segment("curve", 30.0, 25.0, "right", 0.12), Segment("transition", 15.0),
     Segment("tangent", 7.0)],
])
def test_frames_equals_frame(segments):
    track = seed004() if segments is None else make_track(segments)
    s = np.concatenate([np.random.default_rng(3).uniform(-50.0, track.length + 50.0, 2000),
                        [0.0, track.length] + [sg.s_start for sg in track.segments]])[-2000:]
    vec = np.array(track.frames(s))
    pointwise = np.array([track.frame(float(v)) for v in s]).T
    # same formulas, numpy vs math: differences are round-off only
    assert_allclose(vec, pointwise, rtol=0, atol=1e-12)
    assert_allclose(track.curvature_array(s), vec[3], rtol=0, atol=0)
    e = track.cant_array(s)
    assert_allclose(np.arcsin(e / (2.0 * track.rail_half_distance)), vec[4], atol=1e-15)
    assert track.frames(s.reshape(40, -1))[0].shape == (40, s.size // 40)


def test_sharp_track_accuracy():
    """Short, sharp clothoids (R = 25 m): the table refines itself; check against quadrature."""
    track = make_track([Segment("tangent", 20.0), Segment("transition", 15.0),
                        Segment("curve", 30.0, 25.0, "left", 0.1)])

    def heading(q):
        if q <= 20.0:
            return 0.0
        if q <= 35.0:
            return (q - 20.0) ** 2 / (2.0 * 25.0 * 15.0)
        return 15.0 / 50.0 + (q - 35.0) / 25.0

    for s in np.linspace(0.0, 65.0, 53):
        pieces = [0.0] + [j for j in (20.0, 35.0) if j < s] + [float(s)]
        x = sum(integrate.quad(lambda q: math.cos(heading(q)), a, c, epsabs=1e-13)[0]
                for a, c in zip(pieces[:-1], pieces[1:]))
        y = sum(integrate.quad(lambda q: math.sin(heading(q)), a, c, epsabs=1e-13)[0]
                for a, c in zip(pieces[:-1], pieces[1:]))
        fx, fy = track.frame(float(s))[:2]
        assert math.hypot(fx - x, fy - y) < POS_TOL


def test_straight_track():
    track = straight_track()
    assert track.length == 1e9
    assert track.frame(1.0e8) == (1.0e8, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert track.rails(123.0) == (0.0, 0.0, 0.0, 0.0)
    assert all(np.all(a == 0.0) for a in track.rails_array(np.arange(5.0)))
    assert straight_track(250.0).length == 250.0


def test_replace_revalidates():
    track = seed004()
    wide = dataclasses.replace(track, rail_half_distance=0.8)
    assert wide.frame(1200.0)[4] == pytest.approx(math.asin(0.15 / 1.6), rel=1e-14)
    with pytest.raises(TrackConfigError, match=r"rail_half_distance"):
        dataclasses.replace(track, rail_half_distance=-1.0)
    segs = list(track.segments)
    segs[2] = dataclasses.replace(segs[2], radius=0.0)
    with pytest.raises(TrackConfigError, match=r"\[segment #3\] radius"):
        dataclasses.replace(track, segments=tuple(segs))


# ---------------------------------------------------------------------------------------
# spectra and generated irregularities
# ---------------------------------------------------------------------------------------
def test_spectrum_formulas():
    """FRA and ERRI formulas and coefficients of the reference (assessment-and-track.md,
    'Track irregularity spectra'); FRA's A converted from cm^2 rad/m to m^2 rad/m."""
    om = np.array([0.05, 0.3, 1.0, 3.0])
    wc = 0.8245
    for cls, (av, aa) in {1: (1.2107, 3.3634), 5: (0.2095, 0.0762),
                          6: (0.0339, 0.0339)}.items():
        fra = lambda a: 0.25 * a * 1e-4 * wc ** 2 / (om ** 2 * (om ** 2 + wc ** 2))  # noqa: E731
        assert_allclose(spectrum_psd(f"FRA{cls}", om, "profile"), fra(av), rtol=1e-14)
        assert_allclose(spectrum_psd(f"FRA{cls}", om, "alignment"), fra(aa), rtol=1e-14)
    wc, wr = 0.8246, 0.0206
    for level, (av, aa) in {"low": (4.032e-7, 2.119e-7), "high": (1.080e-6, 6.125e-7)}.items():
        erri = lambda a: a * wc ** 2 / ((om ** 2 + wr ** 2) * (om ** 2 + wc ** 2))  # noqa: E731
        assert_allclose(spectrum_psd(f"ERRI_{level}", om, "profile"), erri(av), rtol=1e-14)
        assert_allclose(spectrum_psd(f"ERRI_{level}", om, "alignment"), erri(aa), rtol=1e-14)
    # documented assumption: cross level and gauge use the vertical-profile coefficient
    for name in SPECTRA:
        for comp in ("cross_level", "gauge"):
            assert_allclose(spectrum_psd(name, om, comp), spectrum_psd(name, om, "profile"))
    with pytest.raises(TrackConfigError, match="FRA9"):
        spectrum_psd("FRA9", om)


@pytest.mark.parametrize("name, component", [("FRA5", "profile"), ("FRA5", "alignment"),
                                             ("ERRI_high", "profile"),
                                             ("ERRI_low", "alignment")])
def test_generated_variance_and_periodogram(name, component):
    """One-sided PSD per rad/m: the sample's variance is the integral of S over the band
    (deterministic amplitudes: exact up to quadrature accuracy), and its periodogram at each
    interior Fourier frequency equals the average of S over the frequency's cell
    [Omega - dOmega/2, Omega + dOmega/2] (Simpson's rule here: error ~ (dOmega/Omega)^4 / 100,
    below 1e-7)."""
    lam_min, lam_max, dx = 1.0, 120.0, 0.25
    s, z = generate_irregularity(name, 4000.0, dx, 11, lam_min, lam_max, component=component)
    assert z[-1] == z[0] and s[-1] >= 4000.0 and s[1] - s[0] == dx
    x = z[:-1]
    target = integrate.quad(lambda w: spectrum_psd(name, w, component), 2 * math.pi / lam_max,
                            2 * math.pi / lam_min, limit=400, epsrel=1e-12)[0]
    assert abs(np.mean(x)) < 1e-12
    assert np.mean(x * x) == pytest.approx(target, rel=1e-8)
    n = x.size
    d_omega = 2 * math.pi / (n * dx)
    spec = np.fft.rfft(x)
    omega = np.arange(spec.size) * d_omega
    periodogram = 2.0 * np.abs(spec) ** 2 / n ** 2 / d_omega
    inside = (omega > 2 * math.pi / lam_max + d_omega) & (omega < 2 * math.pi / lam_min - d_omega)
    w = omega[inside]
    cell_mean = (spectrum_psd(name, w - d_omega / 2, component)
                 + 4.0 * spectrum_psd(name, w, component)
                 + spectrum_psd(name, w + d_omega / 2, component)) / 6.0
    assert_allclose(periodogram[inside], cell_mean, rtol=1e-6)
    # the point value differs from the cell mean by ~ (dOmega/Omega)^2: within 0.1 % here
    assert_allclose(periodogram[inside], spectrum_psd(name, w, component), rtol=1e-3)
    outside = (omega < 2 * math.pi / lam_max - d_omega) | (omega > 2 * math.pi / lam_min + d_omega)
    assert np.max(periodogram[outside]) < 1e-20 * np.max(periodogram)


@pytest.mark.parametrize("name, component", [("FRA5", "profile"), ("ERRI_high", "alignment")])
def test_generated_spectrum_welch(name, component):
    r"""Welch estimate of a long sample against the target, band by band.

    Welch (Hann, 50 % overlap, K segments) has about nu = 2K / (1 + 2 * 0.167^2) degrees of
    freedom per frequency (Welch 1967, overlap correlation 0.167 for Hann at 50 %); averaging
    M adjacent bins adds about M/2 independent estimates (adjacent Hann bins are correlated),
    so a band's relative standard deviation for a GAUSSIAN process is sigma = sqrt(4/(nu M)).
    A deterministic-amplitude sample scatters less (its energy per band is fixed; only the
    windowing mixes phases), so these bounds are conservative: each band within 4 sigma and
    sum(((r - 1)/sigma)^2) below the chi-square(8) 99.9 % quantile.
    """
    dx, nper = 0.25, 4096
    s, z = generate_irregularity(name, 64000.0, dx, 7, 1.0, 120.0, component=component)
    x = z[:-1]
    f, s_f = signal.welch(x, fs=1.0 / dx, window="hann", nperseg=nper, noverlap=nper // 2,
                          detrend=False)
    omega, s_omega = 2 * math.pi * f, s_f / (2 * math.pi)     # per 1/m -> per rad/m
    k = (x.size - nper) // (nper // 2) + 1
    nu = 2.0 * k / (1.0 + 2.0 * 0.167 ** 2)
    edges = np.geomspace(2 * math.pi / 50.0, 2 * math.pi / 2.0, 9)   # away from the band edges
    chi2 = 0.0
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (omega >= lo) & (omega < hi)
        m = int(sel.sum())
        ratio = s_omega[sel].mean() / spectrum_psd(name, omega[sel], component).mean()
        sigma = math.sqrt(4.0 / (nu * m))
        assert abs(ratio - 1.0) < 4.0 * sigma, (lo, hi, ratio, sigma)
        chi2 += ((ratio - 1.0) / sigma) ** 2
    assert chi2 < stats.chi2.ppf(0.999, 8)


def test_generation_reproducible():
    a = generate_irregularity("FRA5", 500.0, 0.25, 3, 1.0, 120.0)
    b = generate_irregularity("FRA5", 500.0, 0.25, 3, 1.0, 120.0)
    c = generate_irregularity("FRA5", 500.0, 0.25, 4, 1.0, 120.0)
    assert np.array_equal(a[1], b[1]) and not np.array_equal(a[1], c[1])
    t1 = load_track(TRACKS / "fra5_tangent_1km.toml")
    t2 = load_track(TRACKS / "fra5_tangent_1km.toml")
    assert t1.irregularities == t2.irregularities and t1 == t2
    t3 = load_track(TRACKS / "fra5_tangent_1km.toml", overrides={"irregularities.seed": 2})
    assert t3.irregularities.profile != t1.irregularities.profile


def test_components_independent_and_selectable():
    full = Irregularities.from_spectrum("FRA5", 20000.0, 1)
    only = Irregularities.from_spectrum("FRA5", 20000.0, 1, components=("profile",))
    assert only.profile == full.profile                 # same per-component seed (1, index)
    assert set(only.alignment) == {0.0} and set(only.gauge) == {0.0}
    # independent phases: sample correlations ~ 1/sqrt(N_eff), N_eff ~ 20 km / 60 m ~ 330,
    # so about 0.055 each; 0.25 is more than 4 of those
    r = np.corrcoef([full.alignment, full.profile, full.cross_level, full.gauge])
    assert np.max(np.abs(r - np.eye(4))) < 0.25


def test_rails_formula_and_interpolation():
    """left/right dy = alignment ± gauge/2, dz = profile ± cross_level/2, linear between
    samples; outside a non-periodic sample the end values are held."""
    s = np.arange(6) * 0.5 + 10.0
    al, pr = np.array([0, 1, 2, 3, 4, 5.0]) * 1e-3, np.array([5, 4, 3, 2, 1, 0.0]) * 1e-3
    cl, ga = np.array([1, 1, 2, 2, 3, 3.0]) * 1e-3, np.array([0, 2, 0, 2, 0, 2.0]) * 1e-3
    irr = Irregularities.from_arrays(s, al, pr, cl, ga)
    track = make_track([Segment("tangent", 100.0)], irregularities=irr)
    for j, sj in enumerate(s):
        assert_allclose(track.rails(float(sj)), (al[j] + ga[j] / 2, pr[j] + cl[j] / 2,
                                                 al[j] - ga[j] / 2, pr[j] - cl[j] / 2),
                        rtol=0, atol=1e-15)
    mid = track.rails(10.25)
    assert_allclose(mid, (0.5e-3 + 0.5e-3, 4.5e-3 + 0.5e-3, 0.5e-3 - 0.5e-3, 4.5e-3 - 0.5e-3),
                    atol=1e-15)
    assert track.rails(0.0) == track.rails(10.0)
    assert track.rails(99.0) == track.rails(12.5)
    q = np.random.default_rng(1).uniform(5.0, 15.0, 300)
    assert_allclose(np.array(track.rails_array(q)), np.array([track.rails(v) for v in q]).T,
                    atol=1e-15)


def test_generated_rails_periodic():
    track = load_track(TRACKS / "fra5_tangent_1km.toml",
                       overrides={"irregularities.fade_in": 0.0,
                                  "irregularities.components": list(COMPONENTS)})
    period = track.irregularities.period
    for s in (0.0, 17.3, 640.1):
        assert_allclose(track.rails(s + period), track.rails(s), atol=1e-12)
        assert_allclose(track.rails(s - period), track.rails(s), atol=1e-12)
    q = np.random.default_rng(2).uniform(-200.0, 1200.0, 500)
    assert_allclose(np.array(track.rails_array(q)), np.array([track.rails(v) for v in q]).T,
                    atol=1e-15)
    irr = track.irregularities
    left_dy = track.rails(12.5)[0]
    j = int(round(12.5 / irr.spacing))
    assert left_dy == pytest.approx(irr.alignment[j] + irr.gauge[j] / 2, abs=1e-15)


def test_irregularities_fade_in_from_zero_over_the_run_in():
    """Zero for s <= 0, a raised cosine over the first fade_in metres (default 50 m), the
    sample itself beyond: a vehicle starting on the nominal track is not dropped onto
    displaced rails."""
    faded = load_track(TRACKS / "fra5_tangent_1km.toml")
    raw = load_track(TRACKS / "fra5_tangent_1km.toml",
                     overrides={"irregularities.fade_in": 0.0})
    assert faded.irregularities.fade_in == 50.0
    assert faded.rails(-10.0) == (0.0, 0.0, 0.0, 0.0) == faded.rails(0.0)
    for s in (12.5, 25.0, 40.0):
        w = 0.5 - 0.5 * math.cos(math.pi * s / 50.0)
        assert_allclose(faded.rails(s), np.array(raw.rails(s)) * w, atol=1e-15)
    assert faded.rails(75.0) == raw.rails(75.0)
    q = np.linspace(-20.0, 120.0, 300)
    assert_allclose(np.array(faded.rails_array(q)), np.array([faded.rails(v) for v in q]).T,
                    atol=1e-15)


# ---------------------------------------------------------------------------------------
# CSV
# ---------------------------------------------------------------------------------------
def write(path, text):
    path.write_text(text, encoding="utf-8")
    return path


GEOMETRY = """name = "csv test"
[[segment]]
kind = "tangent"
length = 100.0
"""


def test_csv_loading(tmp_path):
    write(tmp_path / "measured.csv", "# measured 2024\ns, alignment, cross_level\n"
          "0.0, 0.001, 0.002\n0.5, 0.003, 0.000\n1.0, -0.001, 0.004\n")
    toml = write(tmp_path / "t.toml", GEOMETRY + '[irregularities]\nsource = "csv"\n'
                 'file = "measured.csv"\nfade_in = 0.0\n')
    track = load_track(toml)
    irr = track.irregularities
    assert irr.source == "csv" and not irr.periodic and irr.spacing == 0.5
    assert irr.profile == (0.0, 0.0, 0.0) and irr.gauge == (0.0, 0.0, 0.0)
    assert_allclose(track.rails(0.5), (0.003, 0.0, 0.003, 0.0), atol=1e-15)
    assert_allclose(track.rails(0.25), (0.002, 0.0005, 0.002, -0.0005), atol=1e-15)
    assert_allclose(track.rails(50.0), track.rails(1.0), atol=0)     # end value held


def test_csv_resampled(tmp_path):
    write(tmp_path / "m.csv", "s,profile\n0,0\n1,0.002\n1.5,0.001\n")
    track = load_track(write(tmp_path / "t.toml", GEOMETRY + '[irregularities]\nsource = "csv"'
                             '\nfile = "m.csv"\ncomponents = ["profile"]\nfade_in = 0.0\n'))
    irr = track.irregularities
    assert irr.spacing == 0.5 and irr.profile == (0.0, 0.001, 0.002, 0.001)
    assert_allclose(track.rails(1.25)[1], 0.0015, atol=1e-15)


# ---------------------------------------------------------------------------------------
# bad files
# ---------------------------------------------------------------------------------------
SEG_OK = '[[segment]]\nkind = "tangent"\nlength = 10.0\n'
# a valid track with an [irregularities] table header, for the bad-irregularity cases
_IRR = 'name = "x"\n' + SEG_OK + '[irregularities]\n'
_FRA5 = _IRR + 'source = "spectrum"\nspectrum = "FRA5"\n'
BAD = {
    "broken_toml": ('name = "x"\n[[segment]\nkind = "tangent"\n', "invalid TOML"),
    "missing_name": (SEG_OK, "name is missing"),
    "unknown_top": ('name = "x"\nspeed = 3\n' + SEG_OK, "speed = 3"),
    "no_segment": ('name = "x"\n', "segment is missing"),
    "missing_kind": ('name = "x"\n[[segment]]\nlength = 10.0\n', "[segment #1] kind is missing"),
    "unknown_kind": ('name = "x"\n[[segment]]\nkind = "spiral"\nlength = 10.0\n',
                     "[segment #1] kind = 'spiral'"),
    "unknown_key": ('name = "x"\n[[segment]]\nkind = "tangent"\nlength = 10.0\nlenght = 5.0\n',
                    "[segment #1] lenght = 5.0"),
    "radius_on_tangent": ('name = "x"\n[[segment]]\nkind = "tangent"\nlength = 10.0\n'
                          'radius = 300.0\n', "[segment #1] radius = 300.0"),
    "length_zero": ('name = "x"\n[[segment]]\nkind = "tangent"\nlength = 0.0\n',
                    "[segment #1] length = 0.0"),
    "length_type": ('name = "x"\n[[segment]]\nkind = "tangent"\nlength = "long"\n',
                    "[segment #1] length = 'long'"),
    "radius_negative": ('name = "x"\n[[segment]]\nkind = "curve"\nlength = 10.0\n'
                        'radius = -300.0\ndirection = "left"\n', "[segment #1] radius = -300.0"),
    "radius_missing": ('name = "x"\n[[segment]]\nkind = "curve"\nlength = 10.0\n'
                       'direction = "left"\n', "[segment #1] radius is missing"),
    "direction_bad": ('name = "x"\n[[segment]]\nkind = "curve"\nlength = 10.0\nradius = 300.0\n'
                      'direction = "up"\n', "[segment #1] direction = 'up'"),
    "cant_too_big": ('name = "x"\n[[segment]]\nkind = "curve"\nlength = 10.0\nradius = 300.0\n'
                     'direction = "left"\ncant = 2.0\n', "[segment #1] cant = 2.0"),
    "starts_with_transition": ('name = "x"\n[[segment]]\nkind = "transition"\nlength = 10.0\n'
                               + SEG_OK, "[segment #1] kind = 'transition'"),
    "ends_with_transition": ('name = "x"\n' + SEG_OK + '[[segment]]\nkind = "transition"\n'
                             'length = 10.0\n', "[segment #2] kind = 'transition'"),
    "two_transitions": ('name = "x"\n' + SEG_OK + '[[segment]]\nkind = "transition"\n'
                        'length = 10.0\n[[segment]]\nkind = "transition"\nlength = 10.0\n'
                        + SEG_OK, "[segment #3] kind = 'transition'"),
    "unknown_spectrum": (_IRR + 'source = "spectrum"\n'
                         'spectrum = "FRA9"\nseed = 1\n', "[irregularities] spectrum = 'FRA9'"),
    "seed_missing": (_FRA5, "[irregularities] seed is missing"),
    "seed_float": (_FRA5 + 'seed = 1.5\n', "[irregularities] seed = 1.5"),
    "nyquist": (_FRA5 + 'seed = 1\nspacing = 0.5\nwavelength_min = 1.0\n',
                "[irregularities] wavelength_min = 1.0"),
    "band_reversed": (_FRA5 + 'seed = 1\nwavelength_max = 0.9\n',
                      "[irregularities] wavelength_max = 0.9"),
    "bad_component": (_FRA5 + 'seed = 1\ncomponents = ["twist"]\n',
                      "[irregularities] components = ['twist']"),
    "file_with_spectrum": (_FRA5 + 'seed = 1\nfile = "a.csv"\n',
                           "[irregularities] file = 'a.csv'"),
    "unknown_source": (_IRR + 'source = "random"\n',
                       "[irregularities] source = 'random'"),
    "csv_not_found": (_IRR + 'source = "csv"\n'
                      'file = "nowhere.csv"\n', "[irregularities] file = 'nowhere.csv'"),
    "csv_non_monotonic": (_IRR + 'source = "csv"\n'
                          'file = "bad_s.csv"\n', "[irregularities] file = 'bad_s.csv'"),
    "csv_bad_column": (_IRR + 'source = "csv"\n'
                       'file = "bad_col.csv"\n', "column 'twist'"),
    "csv_bad_number": (_IRR + 'source = "csv"\n'
                       'file = "bad_num.csv"\n', "column profile = 'abc'"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_file(tmp_path, case):
    text, needle = BAD[case]
    write(tmp_path / "bad_s.csv", "s,profile\n0,0\n1,0.001\n1,0.002\n")
    write(tmp_path / "bad_col.csv", "s,twist\n0,0\n1,0.001\n")
    write(tmp_path / "bad_num.csv", "s,profile\n0,0\n1,abc\n")
    path = write(tmp_path / f"{case}.toml", text)
    with pytest.raises(TrackConfigError) as info:
        load_track(path)
    msg = str(info.value)
    assert isinstance(info.value, ValueError)
    assert "\n" not in msg                              # one line
    assert msg.startswith(f"{path}: ")                  # names the file
    assert needle in msg, msg                           # names the key (and value)
    assert "expected" in msg
    if case == "csv_non_monotonic":
        assert "line 4, column s = 1.0" in msg and "strictly increasing" in msg


def test_unreadable_file(tmp_path):
    with pytest.raises(TrackConfigError, match="cannot read the track file"):
        load_track(tmp_path / "missing.toml")


# ---------------------------------------------------------------------------------------
# overrides
# ---------------------------------------------------------------------------------------
def test_overrides():
    path = TRACKS / "seed004_route.toml"
    track = load_track(path, overrides={"segment.3.radius": 400.0, "segment.3.cant": 0.12})
    _, _, _, kappa, phi, _ = track.frame(1200.0)
    assert kappa == pytest.approx(-1.0 / 400.0) and phi == pytest.approx(math.asin(0.08))
    assert track.segments[1].curvature_end == pytest.approx(-1.0 / 400.0)
    same = load_track(path, overrides=["segment.3.radius=400", "segment.3.cant=0.12"])
    assert same == track
    left = load_track(path, overrides=["segment.3.direction=left"])
    assert left.frame(1200.0)[3] > 0.0 and left.frame(1200.0)[4] < 0.0
    irr = load_track(path, overrides={"irregularities.source": "spectrum",
                                      "irregularities.spectrum": "ERRI_low",
                                      "irregularities.seed": 5})
    assert irr.irregularities.spectrum == "ERRI_low"
    assert irr.irregularities.period >= irr.length


@pytest.mark.parametrize("overrides, needle", [
    ({"segment.9.radius": 1.0}, "--set segment.9.radius=1.0; expected a segment number"),
    ({"segment.3.raduis": 1.0}, "--set segment.3.raduis=1.0; expected a key of the track"),
    ({"curve.radius": 1.0}, "--set curve.radius=1.0"),
    ({"segment.3.radius": -5.0}, "[segment #3] radius = -5.0; expected a float > 0 [m] "
                                 "(set by --set segment.3.radius=-5.0)"),
    (["segment.3.radius"], "override 'segment.3.radius'; expected key=value"),
])
def test_bad_overrides(overrides, needle):
    path = TRACKS / "seed004_route.toml"
    with pytest.raises(TrackConfigError) as info:
        load_track(path, overrides=overrides)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(str(path)) and needle in msg, msg


def test_track_from_dict_does_not_modify_input():
    data = {"name": "d", "segment": [{"kind": "tangent", "length": 5}]}
    track = track_from_dict(data, overrides={"segment.1.length": 7.0})
    assert track.length == 7.0 and data["segment"][0]["length"] == 5
    assert track.source == "<dict>"

import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt.devices import DeviceError
from hpp_irrt.devices.simulated_user import (
    DEXTERITIES,
    Dexterity,
    SimulatedUser,
    minimum_jerk,
)
from hpp_irrt.sampling import SamplingOptions

from .conftest import se3, space_of

QUIET = Dexterity("quiet", speed=0.2, tremor=0.0, stray=0.0, compliance=0.0, dwell=0.4)


def test_minimum_jerk_profile():
    assert minimum_jerk(0.0) == 0.0 and minimum_jerk(1.0) == pytest.approx(1.0)
    assert minimum_jerk(0.5) == pytest.approx(0.5)
    h = 1e-4
    for tau in (0.0, 1.0):  # zero velocity and acceleration at both ends
        v = (minimum_jerk(tau + h) - minimum_jerk(tau - h)) / (2 * h)
        assert abs(v) < 1e-6
    taus = np.linspace(0, 1, 101)
    assert np.all(np.diff([minimum_jerk(x) for x in taus]) > 0)
    assert (minimum_jerk(0.5 + h) - minimum_jerk(0.5 - h)) / (2 * h) == pytest.approx(1.875)


def test_passes_through_waypoints_at_zero_velocity(ff, guide):
    user = SimulatedUser(ff, guide, QUIET, start_delay=0.5)
    times = user.waypoint_times
    assert times[0] == 0.5 and times[-1] == pytest.approx(user.duration)
    lengths = [ff.distance(guide[i], guide[i + 1]) for i in range(2)]
    assert user.duration == pytest.approx(0.5 + sum(lengths) / QUIET.speed + QUIET.dwell)
    h = 1e-3
    for i, t in enumerate(times):
        q = user.configuration_at(t)
        assert ff.distance(q, guide[i]) < 1e-9
        # metric speed just around the waypoint is ~0 (quadratic in h), far below the mean
        before = ff.distance(user.configuration_at(t - h), q) / h
        after = ff.distance(q, user.configuration_at(t + h)) / h
        assert before < 1e-3 * QUIET.speed and after < 1e-3 * QUIET.speed
    # before the start it holds the first waypoint, after the end the last one
    assert ff.distance(user.configuration_at(0.0), guide[0]) < 1e-12
    assert ff.distance(user.configuration_at(user.duration + 5), guide[-1]) < 1e-12


def test_progress_is_monotonic_and_follows_the_geodesic(ff, guide):
    user = SimulatedUser(ff, guide, QUIET)
    t0, t1 = user.segment_starts[0], user.segment_starts[0] + user.segment_durations[0]
    ts = np.linspace(t0, t1, 200)
    Q = np.array([user.configuration_at(t) for t in ts])
    d_from = np.array([ff.distance(guide[0], q) for q in Q])
    d_to = np.array([ff.distance(q, guide[1]) for q in Q])
    assert np.all(np.diff(d_from) >= -1e-12) and np.all(np.diff(d_to) <= 1e-12)
    # on the geodesic: d(w0, q) + d(q, w1) = d(w0, w1)
    np.testing.assert_allclose(d_from + d_to, ff.distance(guide[0], guide[1]), atol=1e-9)
    # the midpoint in time is the geodesic midpoint (σ(1/2) = 1/2), via the space
    mid = user.configuration_at((t0 + t1) / 2)
    assert ff.distance(mid, ff.interpolate(guide[0], guide[1], 0.5)) < 1e-9


def test_quaternion_stays_unit_with_all_perturbations(ff, guide):
    user = SimulatedUser(ff, guide, "novice", seed=3, compliance=2.0)
    for t in np.linspace(0, user.duration + 1, 300):
        if 5 < t < 5.1:
            user.read(t)
            user.send_force(np.array([0.1, 0, 0, 0.5, 0.2, -0.3]))
        q = user.configuration_at(t)
        assert np.linalg.norm(q[3:]) == pytest.approx(1.0, abs=1e-12)
        assert ff.within_bounds(q)[0]


def test_same_seed_same_samples_different_seed_different(ff, guide):
    ts = np.arange(0, 6, 0.01)

    def run(seed):
        user = SimulatedUser(ff, guide, "medium", seed=seed)
        return np.array([user.read(t).q for t in ts])

    a, b, c = run(7), run(7), run(8)
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - c).max() > 1e-5


def test_read_returns_none_when_nothing_new(ff, guide):
    user = SimulatedUser(ff, guide)
    assert user.read(1.0) is not None
    assert user.read(1.0) is None and user.read(0.5) is None
    assert user.poll(1.5).t == 1.5 and len(user.history) == 1


def deviation(user, ts, space):
    """Tangent deviation of the user from the nominal guide point (metric-weighted)."""
    return np.array(
        [
            space.tangent_weights * space.difference(user.nominal(t), user.configuration_at(t))
            for t in ts
        ]
    )


def test_tremor_is_in_the_physiological_band_with_the_given_rms(ff, guide):
    tremor_only = Dexterity("tremor", speed=0.2, tremor=2e-4, stray=0.0, compliance=0.0)
    user = SimulatedUser(ff, guide, tremor_only, seed=5)
    fs = 200.0
    ts = np.arange(0, 20, 1 / fs)
    D = deviation(user, ts, ff)
    rms = np.sqrt(np.mean(np.sum(D * D, axis=1)))
    assert rms == pytest.approx(2e-4, rel=0.15)
    freqs = np.fft.rfftfreq(len(ts), 1 / fs)
    power = (np.abs(np.fft.rfft(D, axis=0)) ** 2).sum(axis=1)
    peak = freqs[np.argmax(power)]
    assert 8.0 <= peak <= 12.0
    band = (freqs >= 7.9) & (freqs <= 12.1)
    assert power[band].sum() > 0.99 * power.sum()


def rms_distance_to_guide(dexterity, space, guide, seeds=range(4)):
    values = []
    for seed in seeds:
        user = SimulatedUser(space, guide, dexterity, seed=seed)
        ts = np.linspace(user.start_delay, user.duration, 400)
        values += [space.distance(user.nominal(t), user.configuration_at(t)) for t in ts]
    return float(np.sqrt(np.mean(np.square(values))))


def test_novice_strays_more_than_expert(ff, guide):
    novice = rms_distance_to_guide("novice", ff, guide)
    medium = rms_distance_to_guide("medium", ff, guide)
    expert = rms_distance_to_guide("expert", ff, guide)
    assert novice > 2 * medium > 4 * expert
    assert 0.01 < novice < 0.08  # several centimetres
    assert expert < 0.006


def test_straying_is_slow(ff, guide):
    stray_only = Dexterity("stray", speed=0.05, tremor=0.0, stray=0.02, compliance=0.0)
    user = SimulatedUser(ff, guide, stray_only, seed=2)
    fs = 20.0
    ts = np.arange(user.start_delay + 1, user.duration - 1, 1 / fs)
    D = deviation(user, ts, ff)
    freqs = np.fft.rfftfreq(len(ts), 1 / fs)
    power = (np.abs(np.fft.rfft(D - D.mean(0), axis=0)) ** 2).sum(axis=1)
    assert power[freqs <= 0.6].sum() > 0.95 * power.sum()


def test_compliance_drifts_along_a_constant_force(ff, guide):
    k = 0.5
    user = SimulatedUser(ff, guide[:1], QUIET, compliance=k)  # holds one waypoint
    assert user.has_force_output
    f = np.array([0.1, -0.05, 0.0, 0.0, 0.0, 0.4])
    user.read(1.0)
    user.send_force(f)
    for t in np.arange(1.0, 3.0, 0.01):
        user.read(t)
    q = user.read(3.0).q
    v = ff.difference(guide[0], q)
    np.testing.assert_allclose(v, k * 2.0 * f, atol=1e-9)  # drifted k·f·(3 − 1)
    # the force stops: the offset stays
    user.send_force(np.zeros(6))
    np.testing.assert_allclose(ff.difference(guide[0], user.read(10.0).q), k * 2.0 * f, atol=1e-9)
    # deterministic: recomputing an earlier time gives the earlier offset
    np.testing.assert_allclose(
        ff.difference(guide[0], user.configuration_at(2.0)), k * f, atol=1e-9
    )


def test_no_compliance_ignores_forces(ff, guide):
    user = SimulatedUser(ff, guide, QUIET, compliance=0.0)
    assert not user.has_force_output
    user.read(0.1)
    user.send_force(np.ones(6))
    assert ff.distance(user.read(0.4).q, guide[0]) < 1e-12


def test_guide_out_of_bounds_names_the_waypoint(ff, guide):
    bad = guide.copy()
    bad[2, 1] = 1.5
    with pytest.raises(DeviceError, match="waypoint 2.*coordinate 1.*out of bounds"):
        SimulatedUser(ff, bad)


@pytest.mark.parametrize("shape", [(0, 7), (3, 6), (7,)])
def test_guide_shape_is_checked(ff, shape):
    with pytest.raises(DeviceError, match="shape"):
        SimulatedUser(ff, np.zeros(shape))


def test_unknown_dexterity_lists_known(ff, guide):
    with pytest.raises(DeviceError, match="novice, medium, expert"):
        SimulatedUser(ff, guide, "wizard")
    with pytest.raises(DeviceError, match="speed"):
        Dexterity("x", speed=0.0)
    with pytest.raises(DeviceError, match="compliance"):
        SimulatedUser(ff, guide, compliance=-1.0)


def test_presets_order():
    n, m, e = (DEXTERITIES[k] for k in ("novice", "medium", "expert"))
    assert n.speed < m.speed < e.speed
    assert n.tremor > m.tremor > e.tremor == pytest.approx(2e-4)
    assert n.stray > m.stray > e.stray


def test_planar_and_translation2d():
    planar = space_of("planar")
    g = np.array([[-0.5, 0.0, 1.0, 0.0], [0.5, 0.3, np.cos(2.5), np.sin(2.5)]])
    user = SimulatedUser(planar, g, "novice", seed=1)
    for t in np.linspace(0, user.duration, 50):
        q = user.configuration_at(t)
        assert np.hypot(q[2], q[3]) == pytest.approx(1.0, abs=1e-12)
    quiet = SimulatedUser(planar, g, QUIET)
    mid = quiet.configuration_at(quiet.start_delay + quiet.segment_durations[0] / 2)
    assert np.arctan2(mid[3], mid[2]) == pytest.approx(1.25, abs=1e-9)  # half the rotation
    flat = space_of("translation2d")
    user = SimulatedUser(flat, np.array([[0.0, 0.0], [0.3, 0.4]]), QUIET, start_delay=0.0)
    assert user.duration == pytest.approx(0.5 / QUIET.speed)
    np.testing.assert_allclose(user.configuration_at(user.duration / 2), [0.15, 0.2])


def test_orientation_interpolation_uses_the_geodesic(ff):
    g = np.array([se3([0, 0, 0]), se3([0, 0, 0], [0.0, 0.0, 2.0])])
    user = SimulatedUser(ff, g, QUIET, start_delay=0.0)
    t = user.duration / 2
    R = pin.Quaternion(user.configuration_at(t)[3:]).toRotationMatrix()
    np.testing.assert_allclose(R, pin.rpy.rpyToMatrix(0, 0, 1.0), atol=1e-9)


def test_pickles_for_the_device_process(ff, guide):
    import pickle

    user = SimulatedUser(ff, guide, "novice", seed=4)
    copy = pickle.loads(pickle.dumps(user))
    for t in (0.0, 3.3, 7.7):
        np.testing.assert_array_equal(copy.configuration_at(t), user.configuration_at(t))


def test_novice_cuts_through_obstacles_more_than_expert():
    from hpp_irrt import load_problem

    problem = load_problem("silencer")

    def collision_fraction(dexterity):
        fractions = []
        for seed in range(3):
            user = SimulatedUser(problem.space, problem.guide, dexterity, seed=seed)
            ts = np.linspace(0, user.duration, 200)
            Q = np.array([user.configuration_at(t) for t in ts])
            fractions.append(problem.checker.collisions(Q).mean())
        return float(np.mean(fractions))

    assert not problem.checker.collisions(problem.guide).any()
    assert collision_fraction("novice") > 2 * collision_fraction("expert")


def test_start_begins_a_new_run(ff, guide):
    user = SimulatedUser(ff, guide, QUIET, compliance=1.0)
    user.read(5.0)
    user.send_force(np.array([0.1, 0, 0, 0, 0, 0]))
    drifted = user.read(6.0).q
    user.start()
    assert user.read(0.0) is not None  # times restart at 0
    assert ff.distance(user.read(6.0).q, drifted) == pytest.approx(0.1)  # forces forgotten


def test_lengths_are_relative_to_the_problem_scale(guide):
    metre = space_of("freeflyer", 1.0, weight=0.2)
    centimetre = space_of("freeflyer", 100.0, weight=20.0)
    scaled = guide.copy()
    scaled[:, :3] *= 100
    a = SimulatedUser(metre, guide, "novice", seed=4)
    b = SimulatedUser(centimetre, scaled, "novice", seed=4, problem_scale=100.0)
    novice = DEXTERITIES["novice"]
    assert (a.speed, a.tremor_rms, a.stray_rms) == (novice.speed, novice.tremor, novice.stray)
    assert b.speed == pytest.approx(100 * novice.speed)
    assert b.stray_rms == pytest.approx(100 * novice.stray)
    assert b.duration == pytest.approx(a.duration)
    for t in np.linspace(0.0, a.duration, 50):
        qa, qb = a.configuration_at(t), b.configuration_at(t)
        np.testing.assert_allclose(qb[:3], 100 * qa[:3], atol=1e-9)
        np.testing.assert_allclose(qb[3:], qa[3:], atol=1e-12)
    with pytest.raises(DeviceError, match="problem_scale must be > 0"):
        SimulatedUser(metre, guide, problem_scale=0.0)


def test_sigma_grows_as_dexterity_falls_and_absolute_values_convert():
    n, m, e = (DEXTERITIES[k] for k in ("novice", "medium", "expert"))
    assert n.sigma > m.sigma > e.sigma > 0
    assert m.sigma == pytest.approx(SamplingOptions().sigma)  # the default on a 1 m scale
    with pytest.raises(DeviceError, match="sigma must be > 0"):
        Dexterity("x", sigma=0.0)
    # absolute values (problem units, a [guide] table's) become relative ones
    d = m.with_absolute({"speed": 30.0, "stray": 2.0, "dwell": 1.0, "sigma": 5.0}, scale=100.0)
    assert (d.speed, d.stray, d.dwell, d.sigma) == pytest.approx((0.3, 0.02, 1.0, 0.05))
    assert d.tremor == m.tremor and d.name == "medium"


def test_a_waiting_user_stops_while_the_tree_lags_and_resumes_when_it_catches_up(ff, guide):
    patient = QUIET.with_(wait=0.1)
    user = SimulatedUser(ff, guide, patient, start_delay=0.0)
    never = SimulatedUser(ff, guide, QUIET, start_delay=0.0)
    assert user.has_force_output and not never.has_force_output
    lagging = np.array([0.0, 0.0, 0.2, 0.0, 0.0, 0.0])  # the tree 0.2 away: 2 × 0.1, stops
    near = np.array([0.0, 0.05, 0.0, 0.0, 0.0, 0.0])  # within 0.1: full speed
    halfway = np.array([0.15, 0.0, 0.0, 0.0, 0.0, 0.0])  # 1.5 × 0.1: half speed
    assert (user.pace(lagging), user.pace(near)) == (0.0, 1.0)
    assert user.pace(halfway) == pytest.approx(0.5)
    # rotations count through the metric: 0.5 rad at weight 0.2 is a lead of 0.1
    assert user.pace(np.array([0.0, 0.0, 0.0, 0.0, 0.75, 0.0])) == pytest.approx(0.5)
    user.read(1.0)
    user.send_force(lagging)
    stopped = user.read(2.0).q
    np.testing.assert_allclose(stopped, never.configuration_at(1.0), atol=1e-12)
    assert user.guide_time(2.0) == pytest.approx(1.0)
    user.send_force(halfway)
    assert user.guide_time(4.0) == pytest.approx(2.0)
    user.read(4.0)
    user.send_force(near)
    assert user.guide_time(5.0) == pytest.approx(3.0)  # resumed at full speed
    np.testing.assert_allclose(user.read(5.0).q, never.configuration_at(3.0), atol=1e-12)
    # stuck far behind (3 × 0.1 and more): it goes back along the guide, not before its start
    stuck = np.array([0.0, 0.0, 0.0, 1.75, 0.0, 0.0])  # 1.75 rad at weight 0.2: lead 0.35
    assert user.pace(stuck) == -1.0
    user.send_force(stuck)
    assert user.guide_time(6.0) == pytest.approx(2.0)
    np.testing.assert_allclose(user.configuration_at(6.0), never.configuration_at(2.0), atol=1e-12)
    assert user.guide_time(100.0) == 0.0
    user.read(6.0)
    user.send_force(near)
    # a pure function of the forces received: earlier times give what they gave
    np.testing.assert_allclose(user.configuration_at(2.0), stopped, atol=1e-12)
    # it reaches the end of the guide later by the time it waited (2 s) and went back
    # (1 s back, 1 s to come again), and holds the last point
    end = never.duration + 4.0
    assert ff.distance(user.configuration_at(end), guide[-1]) < 1e-12
    assert ff.distance(user.configuration_at(end - 0.5), guide[-1]) > 1e-3
    # a user who never waits ignores the lead: u = t whatever the force
    never.read(1.0)
    never.send_force(lagging)
    assert never.guide_time(3.0) == 3.0
    with pytest.raises(DeviceError, match="wait must be > 0"):
        Dexterity("x", wait=0.0)


def _follow_a_stuck_tree(user, space, q_tree, duration, dt=0.05):
    """The guide clock of ``user`` fed, every ``dt``, the force of a tree stuck at
    ``q_tree`` (``Fa = q_tree ⊖ q_user``) and the lead it measured then."""
    times, clock, leads = [], [], []
    for t in np.arange(dt, duration, dt):
        q = user.read(t).q
        fa = space.difference(q, q_tree)
        user.send_force(fa)
        times.append(t)
        clock.append(user.guide_time(t))
        leads.append(user.lead(fa))
    return np.array(times), np.array(clock), np.array(leads)


def test_a_user_who_waited_in_vain_backs_off_to_show_the_way_again(ff, guide):
    """Hovering at 2 ℓ_w ahead of a tree that does not follow is an equilibrium; after
    ``patience`` seconds of it the user goes back along the guide until the tree is within
    ℓ_w, then comes again — and again while the tree stays stuck."""
    wait, patience = 0.1, 2.0
    q_tree = SimulatedUser(ff, guide, QUIET, start_delay=0.0).configuration_at(1.0)
    patient = SimulatedUser(ff, guide, QUIET.with_(wait=wait, patience=patience), start_delay=0.0)
    still = SimulatedUser(ff, guide, QUIET.with_(wait=wait), start_delay=0.0)
    t, u, lead = _follow_a_stuck_tree(patient, ff, q_tree, 20.0)
    _, u_still, lead_still = _follow_a_stuck_tree(still, ff, q_tree, 20.0)
    # the user who never loses patience hovers for good about 2 ℓ_w ahead
    assert still.backoffs == 0 and np.ptp(u_still[t > 5.0]) < 0.05
    assert lead_still[-1] == pytest.approx(2 * wait, abs=0.02)
    # the patient one: forward, hovering, back, forward again, several times
    assert patient.backoffs >= 3
    du = np.diff(u)
    back = np.flatnonzero(du < -1e-9)
    first_back = t[back[0]]
    hovering = (t < first_back) & (np.concatenate([[1.0], du]) < 0.5 * 0.05)
    assert t[hovering][-1] - t[hovering][0] >= patience - 0.1  # it waited patience s first
    # each back-off ends with the tree within ℓ_w (one step of tolerance) and the user on
    # its way again, never before the start of the guide
    runs = np.split(back, np.flatnonzero(np.diff(back) > 1) + 1)
    for run in runs[:-1]:
        assert lead[run[-1] + 1] <= wait + 0.2 * 0.05
        assert du[run[-1] + 2] > 0.5 * 0.05
    assert u.min() >= 0.0 and u.max() < still.guide_time(20.0) + 1e-9


def test_a_pulled_user_measures_the_tree_lead_from_the_guide_not_from_the_hand(ff, guide):
    """An expert settles 2/3 of the way to the nodes it is pulled to: ``Fa`` from the hand
    shows a third of the real lead, and such a user used to run far ahead of a stuck tree."""
    pulled = SimulatedUser(
        ff, guide, QUIET.with_(wait=0.1, recovery=1.0), compliance=2.0, start_delay=0.0
    )
    fa = np.array([0.0, 0.0, 0.08, 0.0, 0.0, 0.0])  # the nodes 0.08 from the hand
    assert pulled.pace(fa) == 1.0  # within the 0.1 lead: full speed, if the hand were on the guide
    pulled.read(1.0)
    pulled.send_force(fa)
    pulled.read(11.0)
    drift = pulled.drift(11.0)  # settled at k·τ·Fa: 0.16 toward the nodes
    np.testing.assert_allclose(drift, 2.0 * fa, atol=1e-4)
    # the tree is 0.24 from the guide point: beyond 2 × 0.1, so the user goes back
    assert pulled.pace(fa, drift) == pytest.approx(2.0 - 0.24 / 0.1, abs=1e-3)
    pulled.send_force(fa)
    u = pulled.guide_time(11.0)
    assert pulled.guide_time(12.0) == pytest.approx(u - 0.4, abs=1e-3)
    # a user who ignores the pull (no compliance) measures the lead from the hand, on the guide
    still = SimulatedUser(ff, guide, QUIET.with_(wait=0.1), start_delay=0.0)
    still.read(1.0)
    still.send_force(fa)
    assert still.guide_time(3.0) == pytest.approx(3.0)


def test_waiting_is_relative_to_the_problem_scale(guide):
    centimetre = space_of("freeflyer", 100.0, weight=20.0)
    scaled = guide.copy()
    scaled[:, :3] *= 100
    user = SimulatedUser(centimetre, scaled, QUIET.with_(wait=0.1), problem_scale=100.0)
    assert user.wait_lead == pytest.approx(10.0)
    assert user.pace(np.array([15.0, 0, 0, 0, 0, 0])) == pytest.approx(0.5)


def test_a_recovering_user_yields_to_a_force_and_returns_to_the_guide(ff, guide):
    k, tau = 1.0, 0.5
    user = SimulatedUser(ff, guide[:1], QUIET.with_(recovery=tau), compliance=k)
    f = np.array([0.1, -0.05, 0.0, 0.0, 0.0, 0.4])
    user.read(1.0)
    user.send_force(f)
    # first order toward k·τ·f: a hand that yields to the force, not one that keeps drifting
    for dt in (0.25, 0.5, 2.0, 10.0):
        expected = k * tau * f * (1.0 - np.exp(-dt / tau))
        np.testing.assert_allclose(
            ff.difference(guide[0], user.configuration_at(1.0 + dt)), expected, atol=1e-9
        )
    user.read(11.0)
    user.send_force(np.zeros(6))  # the force stops: back to the guide
    offset = ff.difference(guide[0], user.configuration_at(11.0 + 3.0))
    np.testing.assert_allclose(offset, k * tau * f * np.exp(-3.0 / tau), atol=1e-9)
    # without recovery (inf) the offset is the integral of the force, and it stays
    keeper = SimulatedUser(ff, guide[:1], QUIET, compliance=k)
    keeper.read(1.0)
    keeper.send_force(f)
    keeper.read(2.0)
    keeper.send_force(np.zeros(6))
    np.testing.assert_allclose(
        ff.difference(guide[0], keeper.configuration_at(14.0)), k * f, atol=1e-9
    )
    with pytest.raises(DeviceError, match="recovery must be > 0"):
        Dexterity("x", recovery=-1.0)

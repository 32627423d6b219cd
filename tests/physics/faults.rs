//! Track faults: hanging sleepers (one-sided supports) and rail irregularities.

use super::common::{paper, run, scenario_file};

/// A hanging sleeper pair at mid-track (sleepers 82 and 83, a gap larger than any loaded
/// deflection) takes the support away there: the mid-track rail deflection must grow, by
/// tens of percent (two of ~6 supports carrying a wheel are lost), and the gap never closes.
#[test]
fn hanging_sleepers_increase_the_rail_deflection_above_them() {
    let (base, _) = run(&paper(&[]));
    let hang = "track.hanging=[{sleepers = [82, 83], gap = \"5 mm\"}]";
    let (h, _) = run(&paper(&[hang]));
    let (w0, w1) = (
        base.midspan.rail.displacement_m,
        h.midspan.rail.displacement_m,
    );
    eprintln!(
        "mid-track rail: {:.4} mm supported, {:.4} mm hanging",
        w0 * 1e3,
        w1 * 1e3
    );
    assert!(w1 > 1.1 * w0);
    assert!(h
        .hanging
        .iter()
        .all(|s| !s.closed && s.force_max_at_s.is_none()));
}

/// Zones and hanging sleepers given by position name the same sleepers as by index:
/// sleeper j sits at (j + 1) x 0.6 m, so 49.8 m and 50.4 m are sleepers 82 and 83, and the
/// stretch 30..36 m holds sleepers 49..59.
#[test]
fn supports_by_position_equal_supports_by_index() {
    let by_index = paper(&[
        "track.hanging=[{sleepers = [82, 83], gap = \"1 mm\"}]",
        "track.zones=[{first = 49, last = 59, ballast = {stiffness = \"140 MN/m\"}}]",
    ]);
    let by_position = paper(&[
        "track.hanging=[{at = [\"49.8 m\", \"50.5 m\"], gap = \"1 mm\"}]",
        "track.zones=[{from = \"30 m\", to = \"36 m\", ballast = {stiffness = \"140 MN/m\"}}]",
    ]);
    assert_eq!(by_index.track, by_position.track);
}

/// A gap smaller than the loaded sleeper deflection (~0.8 mm) closes under the wheels and
/// carries force; a larger one does not; with the gap closed the rail deflects less than
/// with the sleepers hanging free.
#[test]
fn small_gaps_close_under_load_and_large_ones_do_not() {
    let run_gap = |gap: &str| {
        let hang = format!("track.hanging=[{{sleepers = [82, 83], gap = \"{gap}\"}}]");
        run(&paper(&[&hang, "solver.duration=4 s"])).0
    };
    let small = run_gap("0.2 mm");
    let large = run_gap("3 mm");
    for s in &small.hanging {
        eprintln!(
            "gap 0.2 mm at sleeper {}: closed {}, max {:.1} kN",
            s.sleeper,
            s.closed,
            s.force_max_n / 1e3
        );
        assert!(s.closed && s.force_max_n > 10e3);
    }
    assert!(large.hanging.iter().all(|s| !s.closed));
    assert!(small.midspan.rail.displacement_m < large.midspan.rail.displacement_m);
}

/// A measured profile that is zero everywhere gives the same numbers, bit for bit, as the
/// vehicle on the smooth rail without the irregularity feature.
#[test]
fn a_smooth_profile_changes_nothing() {
    let dir = std::env::temp_dir().join(format!("trackdyn-smooth-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("zero.csv");
    std::fs::write(&csv, "x [m],r [mm]\n0,0\n50,0\n100.2,0\n").unwrap();
    let with = format!("track.irregularity.file={}", csv.display());
    let (a, _) = run(&scenario_file(
        "scenarios/paper-vehicle.toml",
        &["solver.duration=1 s"],
    ));
    let (b, _) = run(&scenario_file(
        "scenarios/paper-vehicle.toml",
        &["solver.duration=1 s", &with],
    ));
    assert_eq!(a.peaks, b.peaks);
    assert_eq!(a.wheels, b.wheels);
    assert_eq!(a.vehicle, b.vehicle);
}

/// Rougher track (FRA class 4) shakes the wheels harder than smoother track (class 6), and
/// both more than the smooth rail; the same seed gives the same run.
#[test]
fn rougher_track_gives_larger_contact_force_variation() {
    let spread = |s: &trackdyn::summary::Summary| {
        s.wheels
            .iter()
            .map(|w| w.contact_force_max_n.unwrap() - w.contact_force_min_n.unwrap())
            .fold(0.0, f64::max)
    };
    let (smooth, _) = run(&scenario_file("scenarios/paper-vehicle.toml", &[]));
    let (c6, _) = run(&scenario_file("scenarios/paper-vehicle-fra6.toml", &[]));
    let (c4, _) = run(&scenario_file("scenarios/paper-vehicle-fra4.toml", &[]));
    let (c4b, _) = run(&scenario_file("scenarios/paper-vehicle-fra4.toml", &[]));
    eprintln!(
        "contact force spread: smooth {:.1} kN, FRA 6 {:.1} kN, FRA 4 {:.1} kN",
        spread(&smooth) / 1e3,
        spread(&c6) / 1e3,
        spread(&c4) / 1e3
    );
    assert!(spread(&smooth) < spread(&c6) && spread(&c6) < spread(&c4));
    assert_eq!(c4, c4b);
}

/// A stiffer zone (a transition to a bridge: pad, ballast and subgrade ten times stiffer
/// over sleepers 90..=120) carries the same static load with less deflection than the plain
/// track, and the deflection under a wheel approaches the closed form of the stiffer
/// foundation inside it (w ~ k^(-3/4) for a Winkler beam: 10^(-3/4) = 0.178 of the plain
/// track's deflection, within 5% since the zone is 18 m long and the bowl ~5 m).
#[test]
fn a_stiffer_zone_deflects_less_as_winkler_theory_predicts() {
    let zone = "track.zones=[{first = 90, last = 120, pad = {stiffness = \"2400 MN/m\"}, ballast = {stiffness = \"700 MN/m\"}, subgrade = {stiffness = \"1300 MN/m\"}}]";
    let sc = paper(&[zone]);
    let sys = trackdyn::fem::assembly::TrackSystem::assemble(&sc.track);
    let plain = trackdyn::fem::assembly::TrackSystem::assemble(&paper(&[]).track);
    let w = |s: &trackdyn::fem::assembly::TrackSystem, x: f64| {
        let l = trackdyn::analysis::point_load(s, x, 1e5).unwrap();
        let u = trackdyn::analysis::static_deflection(s, &[l]).unwrap();
        trackdyn::analysis::rail_value_at(s, &u, x).unwrap()
    };
    // Sleeper 105 is at x = 63.6 m, in the middle of the zone.
    let x = sc.track.sleeper_x(105);
    let ratio = w(&sys, x) / w(&plain, x);
    eprintln!(
        "deflection ratio in the stiff zone {ratio:.4} (Winkler {:.4})",
        10f64.powf(-0.75)
    );
    assert!((ratio / 10f64.powf(-0.75) - 1.0).abs() < 0.05);
    // Outside the zone the track is unchanged.
    let far = sc.track.sleeper_x(30);
    assert!((w(&sys, far) / w(&plain, far) - 1.0).abs() < 1e-6);
}

/// The P2 force at a dipped joint against Jenkins et al. (1974).
///
/// Jenkins's formula solves a lumped model: the wheel (unsprung mass `Mu`, no suspension
/// force but its static load) and one track mass `Mt` on `Kt, Ct`, rigid contact. The
/// track here is chosen so that this model describes it: a stiff pad (1,000 MN/m, so rail
/// and sleeper move together), a light sleeper (150 kg per rail seat) and a massless
/// ballast layer (10 kg: the ballast is a spring, as in Jenkins's track); the vehicle's
/// primary damper is removed and its spring made soft (100 kN/m), so the wheel carries
/// its static load and nothing else, as Jenkins's wheel does. `Mt, Kt, Ct` come from the
/// model's own receptance at the wheel-on-track frequency (see
/// `trackdyn::analysis::jenkins`), not from a fit to the run.
///
/// The joint's response is taken as the difference between the run over the joint and the
/// same run on the smooth rail: that removes the force variation of the sleeper passing
/// (33 Hz at 20 m/s, close to f2 on this track, so ~1-2 kN) and the car's slow motions,
/// which are there with or without the joint. The ramps are 6 m long so that the entry
/// kink's response has died away (`e^(-zeta w2 a / v)`, computed) when the wheel reaches
/// the bottom.
///
/// Two comparisons, both on the P2 rise above the force just before the joint:
/// 1. The model against the lumped model solved exactly (same `Mu, Mt, Kt, Ct`, the same
///    Gaussian smoothing over the same interval to remove the P1 ringing). Budget: the
///    Hertz spring's compliance (Jenkins's P2 model has rigid contact; its effect is
///    computed from the lumped model with the linearised Hertz spring in series), the
///    entry kink's remainder (computed), ringing left after the smoothing (gain 0.11 at
///    8 f2 on ringing of ~10% of the rise: 1%) and the one-mode representation of a beam
///    on discrete supports (the largest relative error of the one-mode wheel-on-track
///    compliance over 0..2 f2, computed from the receptance). Ignoring the track damping
///    would move P2 by ~pi zeta / 2 ~ 15-19%; taking Jenkins's spring force for the
///    contact force, by 1 / share - 1 ~ 17-32%.
/// 2. Jenkins's closed form itself, which gives the track spring force `Kt z` to first
///    order in damping: the wheel-rail force is the wheel's share `Mu / (Mu + Mt)` of the
///    spring and damper force. The model's P2 rise must equal `share x (P2_J - P0)` within
///    the budget of (1) plus the exactly computed difference between the formula and the
///    lumped model's contact force (the damper term and the `O(zeta^2)` remainder).
#[test]
fn dipped_joint_p2_against_jenkins() {
    // The paper's wheelset (1,100 kg per wheel) and a heavy one (2,000 kg: Mt / Mu halves,
    // the P1 ringing is slower), and a shallow joint (the response must scale).
    for (wheel_mass, angle) in [("1100 kg", 0.01), ("2000 kg", 0.01), ("1100 kg", 0.002)] {
        p2_against_jenkins(wheel_mass, angle);
    }
}

fn p2_against_jenkins(wheel_mass: &str, angle: f64) {
    use trackdyn::analysis::jenkins::{
        measure, p2_search_from, smoothed_peak, EquivalentTrack, JointCrossing, LumpedJoint,
        ONE_MODE_VALID, SMOOTHING_SIGMA_PER_PERIOD,
    };
    use trackdyn::fem::assembly::TrackSystem;
    use trackdyn::units::Q;
    let (joint, half_length) = (50.1, 6.0);
    let defect = format!(
        "track.defects=[{{kind = \"dipped-joint\", position = \"{joint} m\", total_angle = \"{} mrad\", half_length = \"{half_length} m\"}}]",
        angle * 1e3
    );
    let wheel = format!("train.vehicle.wheel_mass={wheel_mass}");
    let common = [
        "pad.stiffness=1000 MN/m",
        "sleeper.mass=150 kg",
        "ballast.mass=10 kg",
        "train.vehicle.primary_damping=0 kN*s/m",
        "train.vehicle.primary_stiffness=100 kN/m",
        wheel.as_str(),
        // The leading wheel starts at 23 m and reaches the joint at 1.355 s.
        "solver.duration=1.42 s",
    ];
    let mut with_joint = common.to_vec();
    with_joint.push(&defect);
    let sc = scenario_file("scenarios/dipped-joint.toml", &with_joint);
    let smooth = scenario_file(
        "scenarios/dipped-joint.toml",
        &[&common[..], &["track.defects=[]"]].concat(),
    );
    let trackdyn::model::Loading::Vehicle(v) = &sc.loading else {
        unreachable!()
    };
    let sys = TrackSystem::assemble(&sc.track);
    let mu = v.model.params.wheel_mass;
    let p0 = v.model.static_wheel_loads()[0];
    let speed = v.speed.value();
    let eq = EquivalentTrack::at_wheel(&sys, joint, mu, None).unwrap();
    let kh = v.contact.linearised_at(p0);
    let eq_hertz = EquivalentTrack::at_wheel(&sys, joint, mu, Some(Q::si(kh))).unwrap();
    let crossing = JointCrossing {
        static_load: Q::si(p0),
        total_angle: Q::si(angle),
        speed: v.speed,
        unsprung: mu,
    };
    let zeta = eq.damping_ratio(mu);
    let lumped = crossing.lumped(&eq);
    let period = lumped.period();
    let sigma = SMOOTHING_SIGMA_PER_PERIOD * period;

    // The run's summary carries the same estimate and its own reading of P1 and P2.
    let (summary, rec) = run(&sc);
    let (_, rec_smooth) = run(&smooth);
    let est = summary.joints[0].jenkins.as_ref().unwrap();
    assert_eq!(est.p2_n, crossing.jenkins_p2(&eq));
    assert_eq!(est.period_s, period);
    assert!(summary.joints[0].wheels[0].is_some_and(|m| m.p2_n.is_some()));
    assert!(
        est.one_mode_error < ONE_MODE_VALID,
        "{}",
        est.one_mode_error
    );
    // The joint's own response: the leading wheel's force minus the smooth-rail run's.
    let dt = sc.solver.time_step;
    let k0 = rec.wheels.iter().position(|w| w[0].x >= joint).unwrap();
    let diff: Vec<f64> = rec
        .wheels
        .iter()
        .zip(&rec_smooth.wheels)
        .map(|(a, b)| p0 + a[0].force - b[0].force)
        .collect();
    let n_before = (period / 8.0 / dt).round() as usize;
    let m = measure(&diff[k0 - n_before..k0], &diff[k0..], dt, period).unwrap();
    let (before, p2_model) = (m.before_n, m.p2_n.expect("a P2 hump"));
    // The lumped model's contact force, sampled and smoothed the same way over the same
    // interval.
    let (from, to) = (p2_search_from(m.p1_after_s, period), 0.5 * period);
    let lumped_peak = |l: &LumpedJoint| {
        let f: Vec<f64> = (0..(period / dt) as usize)
            .map(|i| l.contact_force_at(i as f64 * dt))
            .collect();
        smoothed_peak(&f, dt, sigma, from, to).unwrap().1
    };
    let p2_lumped = lumped_peak(&lumped);
    let p2_hertz = lumped_peak(&crossing.lumped(&eq_hertz));

    let rise_model = p2_model - before;
    let rise_lumped = p2_lumped - p0;
    let hertz_effect = ((p2_hertz - p0) / rise_lumped - 1.0).abs();
    let entry = 0.5 * (-zeta * std::f64::consts::TAU * eq.frequency_hz * half_length / speed).exp();
    let budget = hertz_effect + entry + 0.01 + est.one_mode_error;
    let share = lumped.wheel_share();
    let rise_jenkins = share * (est.p2_n - p0);
    let formula_gap = ((lumped.contact_force_peak() - p0) / rise_jenkins - 1.0).abs();
    eprintln!(
        "Mu = {wheel_mass}, 2 alpha = {} mrad: track at {:.1} Hz as Mt {:.0} kg, Kt {:.1} MN/m, Ct {:.1} kN s/m, zeta {zeta:.3}, share {share:.3}; P2: model rise {:.2} kN at {:.1} ms, lumped {:.2} kN ({:+.2}%, budget {:.2}% = Hertz {:.2}% + entry {:.2}% + ringing 1% + one-mode {:.2}%); Jenkins {:.2} kN, x share {:.2} kN ({:+.2}%, budget {:.2}%)",
        angle * 1e3,
        eq.frequency_hz,
        eq.mass.value(),
        eq.stiffness.value() / 1e6,
        eq.damping.value() / 1e3,
        rise_model / 1e3,
        m.p2_after_s.unwrap() * 1e3,
        rise_lumped / 1e3,
        100.0 * (rise_model / rise_lumped - 1.0),
        100.0 * budget,
        100.0 * hertz_effect,
        100.0 * entry,
        100.0 * est.one_mode_error,
        (est.p2_n - p0) / 1e3,
        rise_jenkins / 1e3,
        100.0 * (rise_model / rise_jenkins - 1.0),
        100.0 * (budget + formula_gap)
    );
    assert!(
        (rise_model / rise_lumped - 1.0).abs() <= budget,
        "{wheel_mass}"
    );
    assert!(
        (rise_model / rise_jenkins - 1.0).abs() <= budget + formula_gap,
        "{wheel_mass}"
    );
}

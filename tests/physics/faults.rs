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
/// its static load and nothing else, as Jenkins's wheel does. The joint has 3 m ramps so
/// that the entry kink's response has died away (factor `e^(-zeta w2 a / v)`) when the
/// wheel reaches the bottom. `Mt, Kt, Ct` come from the model's own receptance at the
/// wheel-on-track frequency (see `trackdyn::analysis::jenkins`), not from a fit to the run.
///
/// Two comparisons, both on the P2 rise above the load just before the joint:
/// 1. The model's contact force against the lumped model solved exactly (same `Mu, Mt,
///    Kt, Ct`, same T2/8 moving average to remove the P1 ringing). Budget: the Hertz
///    spring's compliance (Jenkins's P2 model has rigid contact; its effect is computed
///    below from the lumped model with the Hertz spring in series, ~2%), the entry kink's
///    remainder (computed, <0.5%), ringing left after the average (<1%) and the one-mode
///    representation of a beam on discrete supports (second order in the distance from
///    the matched frequency, ~zeta^2 ~ 1.5%): 5% in all.
/// 2. Jenkins's closed form itself, which gives the track spring force `Kt z` to first
///    order in damping: the wheel-rail force is the wheel's share `Mu / (Mu + Mt)` of the
///    spring and damper force. The model's P2 rise must equal `share x (P2_J - P0)` within
///    the budget of (1) plus the exactly computed difference between the formula and the
///    lumped model's contact force (the damper term and the `O(zeta^2)` remainder).
#[test]
fn dipped_joint_p2_against_jenkins() {
    use trackdyn::analysis::jenkins::{smoothed_peak, EquivalentTrack, JointCrossing};
    use trackdyn::fem::assembly::TrackSystem;
    use trackdyn::units::Q;
    let (joint, half_length, angle) = (50.1, 3.0, 0.01);
    let defect = format!(
        "track.defects=[{{kind = \"dipped-joint\", position = \"{joint} m\", total_angle = \"{} mrad\", half_length = \"{half_length} m\"}}]",
        angle * 1e3
    );
    let sc = scenario_file(
        "scenarios/dipped-joint.toml",
        &[
            &defect,
            "pad.stiffness=1000 MN/m",
            "sleeper.mass=150 kg",
            "ballast.mass=10 kg",
            "train.vehicle.primary_damping=0 kN*s/m",
            "train.vehicle.primary_stiffness=100 kN/m",
            // The leading wheel starts at 23 m and reaches the joint at 1.355 s.
            "solver.duration=1.42 s",
        ],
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
        total_angle: angle,
        speed,
        unsprung: mu,
    };
    let zeta = eq.damping_ratio(mu);
    let lumped = crossing.lumped(&eq);
    let period = lumped.period();
    let window = period / 8.0;

    let (_, rec) = run(&sc);
    let dt = sc.solver.time_step;
    let k0 = rec.wheels.iter().position(|w| w[0].x >= joint).unwrap();
    let force: Vec<f64> = rec.wheels.iter().map(|w| w[0].force).collect();
    let n_win = (window / dt).round() as usize;
    let before = force[k0 - n_win..k0].iter().sum::<f64>() / n_win as f64;
    let after = &force[k0..];
    // P1: the largest force within T2/8 of the joint; its ringing ends at the first trough.
    let i1 = (0..n_win)
        .max_by(|a, b| after[*a].total_cmp(&after[*b]))
        .unwrap();
    let mut trough = i1;
    while after[trough + 1] < after[trough] {
        trough += 1;
    }
    let from = trough as f64 * dt + 0.5 * window;
    let to = 0.5 * period;
    let (t_model, p2_model) = smoothed_peak(after, dt, window, from, to).expect("model P2 hump");
    let sampled = |l: &trackdyn::analysis::jenkins::LumpedJoint| -> Vec<f64> {
        (0..after.len())
            .map(|i| l.contact_force_at(i as f64 * dt))
            .collect()
    };
    let (_, p2_lumped) = smoothed_peak(&sampled(&lumped), dt, window, from, to).unwrap();
    let (_, p2_hertz) =
        smoothed_peak(&sampled(&crossing.lumped(&eq_hertz)), dt, window, from, to).unwrap();

    let rise_model = p2_model - before;
    let rise_lumped = p2_lumped - p0;
    let hertz_effect = ((p2_hertz - p0) / rise_lumped - 1.0).abs();
    let entry = 0.5 * (-zeta * std::f64::consts::TAU * eq.frequency_hz * half_length / speed).exp();
    let budget = hertz_effect + entry + 0.01 + 1.5 * zeta * zeta;
    let jenkins = crossing.jenkins_p2(&eq);
    let share = lumped.wheel_share();
    let rise_jenkins = share * (jenkins - p0);
    let formula_gap = ((lumped.contact_force_peak() - p0) / rise_jenkins - 1.0).abs();
    eprintln!(
        "equivalent track at {:.1} Hz: Mt {:.0} kg, Kt {:.1} MN/m, Ct {:.1} kN s/m, zeta {zeta:.3}; wheel share {share:.3}",
        eq.frequency_hz,
        eq.mass.value(),
        eq.stiffness.value() / 1e6,
        eq.damping.value() / 1e3
    );
    eprintln!(
        "P0 {:.2} kN, before the joint {:.2} kN; P1 {:.1} kN; P2 model {:.2} kN at {:.1} ms, lumped {:.2} kN, Jenkins {:.2} kN (x share: rise {:.2} kN)",
        p0 / 1e3,
        before / 1e3,
        after[i1] / 1e3,
        p2_model / 1e3,
        t_model * 1e3,
        p2_lumped / 1e3,
        jenkins / 1e3,
        rise_jenkins / 1e3
    );
    eprintln!(
        "rises: model {:.2} kN, lumped {:.2} kN ({:+.2}%, budget {:.2}% = Hertz {:.2}% + entry {:.2}% + ringing 1% + one-mode {:.2}%); vs Jenkins x share {:+.2}% (budget {:.2}%)",
        rise_model / 1e3,
        rise_lumped / 1e3,
        100.0 * (rise_model / rise_lumped - 1.0),
        100.0 * budget,
        100.0 * hertz_effect,
        100.0 * entry,
        150.0 * zeta * zeta,
        100.0 * (rise_model / rise_jenkins - 1.0),
        100.0 * (budget + formula_gap)
    );
    assert!((rise_model / rise_lumped - 1.0).abs() <= budget);
    assert!((rise_model / rise_jenkins - 1.0).abs() <= budget + formula_gap);
}

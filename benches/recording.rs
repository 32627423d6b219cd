//! The cost of the Rerun recording: the paper scenario run without a recorder and with the
//! default recording, in-process, side by side (alternating, best of a few repetitions;
//! target: the recorded run at most 1.10x the unrecorded one). Prints the times, their
//! ratio, the file size, and the peak resident set size of each run (`VmHWM`, reset before
//! each run through `/proc/self/clear_refs`), whose difference is the recording's memory,
//! and how long the recording's `finish` takes after the time loop (the writer catching up,
//! the summary, the file's footer, the commit).
//!
//! `cargo bench --bench recording` (release).

use std::path::Path;
use std::time::Instant;

use trackdyn::observe::{Frame, Recorder, RunInfo, Summary};
use trackdyn::record::rerun_rec::StandaloneRecording;
use trackdyn::record::Fanout;
use trackdyn::scenario::Scenario;
use trackdyn::simulation::{run_prepared, Control, Prepared};

mod common;

const REPEATS: usize = 5;

/// Reset the peak resident set size to the current one (Linux: `echo 5 >
/// /proc/self/clear_refs`); false where that is not possible.
fn reset_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// CPU time of this process so far, all threads (ended ones included), s: `utime + stime`
/// of `/proc/self/stat`, in clock ticks of 10 ms (NaN where it cannot be read).
fn cpu_s() -> f64 {
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            // Fields after the command name in parentheses: state is field 3, utime 14.
            let rest = s.rsplit_once(')')?.1;
            let f: Vec<&str> = rest.split_whitespace().collect();
            let t = |i: usize| f.get(i - 3)?.parse::<f64>().ok();
            Some((t(14)? + t(15)?) / 100.0)
        })
        .unwrap_or(f64::NAN)
}

/// An observer that notes when the run's `finish` reaches it: placed before the recording,
/// it marks the end of the time loop and the summary.
#[derive(Default)]
struct FinishMark(Option<Instant>);

impl Recorder for FinishMark {
    fn start(&mut self, _: &RunInfo) -> trackdyn::Result<()> {
        Ok(())
    }
    fn frame(&mut self, _: &Frame) -> trackdyn::Result<()> {
        Ok(())
    }
    fn finish(&mut self, _: &Summary) -> trackdyn::Result<()> {
        self.0 = Some(Instant::now());
        Ok(())
    }
}

/// `values`, each as `show` writes it, separated by spaces.
fn listed(values: &[f64], show: impl Fn(f64) -> String) -> String {
    values
        .iter()
        .map(|&v| show(v))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Peak resident set size since the last reset, MB.
fn peak_mb() -> f64 {
    common::peak_rss_kb().map_or(f64::NAN, |kb| kb as f64 / 1024.0)
}

fn main() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml");
    let sc = Scenario::load(&file, &[]).expect("the paper scenario loads");
    let prepared = Prepared::new(&sc).expect("the paper scenario is stable");
    let dir = std::env::temp_dir().join(format!("trackdyn-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let out = dir.join("paper.rrd");

    let mut bare = f64::INFINITY;
    let mut recorded = f64::INFINITY;
    let mut ratios = Vec::new();
    let mut tails = Vec::new();
    let (mut bare_peak, mut rec_peak) = (0.0f64, 0.0f64);
    let (mut bare_cpu, mut rec_cpu) = (0.0, 0.0);
    let resets = reset_peak();
    let mut steps = 0;
    for _ in 0..REPEATS {
        reset_peak();
        let c = cpu_s();
        let t = Instant::now();
        let s = run_prepared(&prepared, &mut Fanout(Vec::new()), Control::default())
            .expect("run without recording");
        let b = t.elapsed().as_secs_f64();
        bare_cpu += cpu_s() - c;
        bare_peak = bare_peak.max(peak_mb());
        steps = s.steps;

        reset_peak();
        let c = cpu_s();
        let t = Instant::now();
        let mut rec = StandaloneRecording::create(&out, false).expect("staged recording");
        let mut mark = FinishMark::default();
        run_prepared(
            &prepared,
            &mut Fanout(vec![&mut mark, &mut rec]),
            Control::default(),
        )
        .expect("run with recording");
        drop(rec);
        let r = t.elapsed().as_secs_f64();
        if let Some(m) = mark.0 {
            tails.push(m.elapsed().as_secs_f64() * 1e3);
        }
        rec_cpu += cpu_s() - c;
        rec_peak = rec_peak.max(peak_mb());
        bare = bare.min(b);
        recorded = recorded.min(r);
        ratios.push(r / b);
    }
    let size = std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0);
    let _ = std::fs::remove_dir_all(&dir);
    ratios.sort_by(f64::total_cmp);
    println!("paper scenario, {steps} steps, {REPEATS} pairs (best of each):");
    println!("  without recording  {bare:8.3} s");
    println!(
        "  with recording     {recorded:8.3} s  ({:.2}x; target <= 1.10x)",
        recorded / bare
    );
    tails.sort_by(f64::total_cmp);
    println!(
        "  pair ratios        {}",
        listed(&ratios, |r| format!("{r:.2}x"))
    );
    println!(
        "  after the loop     {} ms (the recording's finish: the writer catching up, footer, commit)",
        listed(&tails, |t| format!("{t:.1}"))
    );
    let n = REPEATS as f64;
    println!(
        "  CPU (all threads)  {:8.3} s without, {:.3} s with: the recording takes {:.3} s ({:.0}% of the run's)",
        bare_cpu / n,
        rec_cpu / n,
        (rec_cpu - bare_cpu) / n,
        100.0 * (rec_cpu - bare_cpu) / bare_cpu
    );
    println!("  recording          {:8.2} MB", size as f64 / 1e6);
    if resets {
        println!(
            "  peak RSS           {bare_peak:8.1} MB without, {rec_peak:.1} MB with ({:+.1} MB; target < 100 MB)",
            rec_peak - bare_peak
        );
    } else {
        println!("  peak RSS           {rec_peak:8.1} MB (process, could not be reset per run)");
    }
}

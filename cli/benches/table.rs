//! `cargo bench --bench table -- --out results/bench`: the benchmark table of issue 11 — the baseline
//! flight, the plans of Missions A–D on one thread and on two (with the same numbers), the Monte
//! Carlo of Mission A, the Monte Carlo of Mission A at 180 s latency (with the runs that leave the
//! airspace without termination), the GFS scenario load and the robust plans of Missions A and West:
//! wall time, and
//! instructions counted by `valgrind --tool=callgrind` (deterministic for a given binary and input;
//! "n/a" when valgrind is not installed), each with its ratio to the table it replaces
//! (`bench.json` in the same folder). Without `--out` the table is printed.
//!
//! Instruction counts are differences of two runs of this binary under callgrind (e.g. 3 flights
//! minus 1 flight, halved), so start-up and set-up are not counted. `--workload NAME --count N` runs
//! one workload alone; that is what callgrind is pointed at.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use std::time::Instant;
use zpb::bench::{median, median_time};
use zpb::{plan, plan_each, Mission, PlanResult, Quiet};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

fn mission(name: &str) -> Mission {
    Mission::from_path(format!("{ROOT}/strategies/{name}.json")).unwrap_or_else(|e| fail(&e.to_string()))
}

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(1)
}

/// Runs one workload `count` times (0 = set-up only).
fn workload(name: &str, count: usize) {
    let ok = |r: Result<(), zpb::ZpbError>| r.unwrap_or_else(|e| fail(&e.to_string()));
    match name {
        "flight" => {
            let s = zpb::Scenario::embedded_default();
            for _ in 0..count {
                ok(zpb::simulate(&s, &zpb::Strategy::None {}).map(|_| ()));
            }
        }
        "plan-a" => {
            let m = mission("mission-a");
            for _ in 0..count {
                ok(plan(&m, &Quiet).map(|_| ()));
            }
        }
        "montecarlo" => {
            let m = mission("mission-a");
            let strategy = plan(&m, &Quiet).unwrap_or_else(|e| fail(&e.to_string())).strategy;
            if count > 0 {
                ok(zpb::monte_carlo(&m, &strategy, m.dispersions(), count, 1, &Quiet).map(|_| ()));
            }
        }
        "long-float-timed" | "long-float-closed" => {
            let (s, strategy) = long_float(name);
            for _ in 0..count {
                ok(zpb::simulate(&s, &strategy).map(|_| ()));
            }
        }
        "gfs-load" => {
            for _ in 0..count {
                ok(zpb::Scenario::from_path(format!("{ROOT}/scenarios/gfs-2011-01-15.json")).map(|_| ()));
            }
        }
        other => fail(&format!(
            "unknown workload {other} (flight, plan-a, montecarlo, gfs-load, long-float-timed, long-float-closed)"
        )),
    }
}

/// The long-float workload (`benches/data/`): its scenario and the timed or closed-loop strategy.
fn long_float(name: &str) -> (zpb::Scenario, zpb::Strategy) {
    let scenario = zpb::Scenario::from_path(format!("{ROOT}/benches/data/long-float-scenario.json"))
        .unwrap_or_else(|e| fail(&e.to_string()));
    let file = if name == "long-float-timed" { "long-float-timed" } else { "long-float-closed-loop" };
    let strategy =
        zpb::Strategy::from_path(format!("{ROOT}/benches/data/{file}.json")).unwrap_or_else(|e| fail(&e.to_string()));
    (scenario, strategy)
}

/// Instructions of one process (`exe` with `args`, on one rayon thread) under callgrind, or `None`
/// without valgrind.
fn callgrind(tag: &str, exe: &Path, args: &[&str]) -> Option<f64> {
    let out = std::env::temp_dir().join(format!("zpb-bench-callgrind-{}-{tag}", std::process::id()));
    let o = Command::new("valgrind")
        .args(["--tool=callgrind", &format!("--callgrind-out-file={}", out.display())])
        .arg(exe)
        .args(args)
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .ok()?;
    let _ = std::fs::remove_file(&out);
    let text = String::from_utf8_lossy(&o.stderr);
    let line = text.lines().find(|l| l.contains("Collected :"))?;
    line.rsplit(':').next()?.trim().parse().ok()
}

/// Instructions of a whole `zpb simulate --json` process (the embedded default).
fn process_instructions() -> Option<f64> {
    callgrind("process", Path::new(env!("CARGO_BIN_EXE_zpb")), &["simulate", "--json"])
}

/// Instructions of `count` workloads.
fn instructions(name: &str, count: usize) -> Option<f64> {
    let exe = std::env::current_exe().ok()?;
    callgrind(&format!("{name}-{count}"), &exe, &["--workload", name, "--count", &count.to_string()])
}

/// Per-unit instructions: (count `b` − count `a`) / (`b` − `a`).
fn per_unit(name: &str, a: usize, b: usize) -> Option<f64> {
    Some((instructions(name, b)? - instructions(name, a)?) / (b - a) as f64)
}

/// One thread against two, interleaved: `reps` rounds of (1 thread, 2 threads), so that both see the
/// same load on a shared machine. Returns the median time on each, the median of the rounds'
/// ratios, and each side's last result.
fn one_vs_two<T: Send>(reps: usize, work: impl Fn() -> T + Sync) -> ([f64; 2], f64, [T; 2]) {
    let mut times = [Vec::new(), Vec::new()];
    let mut ratios = Vec::new();
    let mut last = [None, None];
    for _ in 0..reps.max(1) {
        let mut round = [0.0; 2];
        for (i, threads) in [1, 2].into_iter().enumerate() {
            let t0 = Instant::now();
            last[i] = Some(on_threads(threads, &work));
            round[i] = t0.elapsed().as_secs_f64();
            times[i].push(round[i]);
        }
        ratios.push(round[0] / round[1]);
    }
    let [a, b] = last.map(|x| x.expect("at least one round"));
    ([median(&times[0]), median(&times[1])], median(&ratios), [a, b])
}

fn on_threads<T: Send>(n: usize, work: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap_or_else(|e| fail(&e.to_string())).install(work)
}

/// Two hours of 1 Hz telemetry (CSV text) of a truth flight: the paper's balloon 4 kg lighter under
/// Mission A's strategy; with the nominal scenario and the strategy that `zpb track` is given.
fn track_telemetry() -> (String, zpb::Scenario, zpb::Strategy) {
    let sc = zpb::Scenario::embedded_default();
    let strategy = zpb::Strategy::paper(1800.0, 10_000.0, 1.023).unwrap_or_else(|e| fail(&e.to_string()));
    let truth = sc.with_helium_mass(sc.helium_mass_kg() - 4.0).unwrap_or_else(|e| fail(&e.to_string()));
    let f = zpb::simulate_with(&truth, &strategy, &zpb::SimOptions::default().sample_interval_s(1.0))
        .unwrap_or_else(|e| fail(&e.to_string()));
    let mut csv = String::from("time_utc,latitude_deg,longitude_deg,altitude_m\n");
    for s in f.samples.iter().filter(|s| s.t_s > 0.0 && s.t_s <= 7200.0) {
        let st = &s.state;
        csv.push_str(&format!(
            "{},{:.6},{:.6},{:.1}\n",
            sc.launch_time().plus_seconds(s.t_s).format(0),
            st.latitude_deg(),
            st.longitude_deg(),
            st.altitude_m
        ));
    }
    (csv, sc, strategy)
}

/// One row of the table.
struct Row {
    key: &'static str,
    what: String,
    seconds: f64,
    instructions: Option<f64>,
}

fn measure() -> Vec<Row> {
    let mut rows = Vec::new();
    let b = zpb::bench::time_baseline(50).unwrap_or_else(|e| fail(&e.to_string()));
    rows.push(Row {
        key: "flight",
        what: format!(
            "baseline flight ({:.2} h, {} steps, {} right-hand-side calls), median of 50, 1 thread",
            b.flight_time_h, b.accepted_steps, b.rhs_evaluations
        ),
        seconds: b.median_ms / 1e3,
        instructions: per_unit("flight", 1, 3),
    });
    let per_hour = |ins: Option<f64>, hours: f64| ins.map(|i| i / hours);
    let base_per_hour = per_hour(rows[0].instructions, b.flight_time_h);
    for (key, name, what) in [
        ("long-float-timed", "long-float-timed", "open loop: ballast at 0.08 kg/s from 17 km down"),
        ("long-float-closed", "long-float-closed", "closed loop: PI ballast law sampled every 60 s"),
    ] {
        let (sc, strategy) = long_float(name);
        let f = zpb::simulate(&sc, &strategy).unwrap_or_else(|e| fail(&e.to_string()));
        let hours = f.final_time_s / 3600.0;
        let (t, _) = median_time(9, || zpb::simulate(&sc, &strategy)).unwrap_or_else(|e| fail(&e.to_string()));
        let ins = per_unit(name, 1, 2);
        rows.push(Row {
            key,
            what: format!(
                "long float, {what} (benches/data, {hours:.2} h, {} steps, {} right-hand-side calls): per simulated hour, median of 9",
                f.accepted_steps, f.rhs_evaluations
            ),
            seconds: t / hours,
            instructions: per_hour(ins, hours),
        });
        rows.push(Row {
            key: if name == "long-float-timed" {
                "long-float-timed-per-hour-ratio"
            } else {
                "long-float-closed-per-hour-ratio"
            },
            what: format!(
                "long float, {}: instructions per simulated hour over the baseline flight's",
                what.split(':').next().unwrap_or(what)
            ),
            seconds: match (per_hour(ins, hours), base_per_hour) {
                (Some(a), Some(b)) => a / b,
                _ => f64::NAN,
            },
            instructions: None,
        });
    }
    // The simulate process beyond its flight: start-up, the lazy tables, the summary and the output.
    let exe = env!("CARGO_BIN_EXE_zpb");
    let (process_s, _) = median_time(41, || {
        Command::new(exe).args(["simulate", "--json"]).output().map(|o| std::hint::black_box(o.stdout.len()))
    })
    .unwrap_or_else(|e| fail(&e.to_string()));
    rows.push(Row {
        key: "simulate-beyond-flight",
        what: "`zpb simulate --json` process beyond its flight (start-up, lazy tables, summary, output; process wall time minus the flight's), median of 41".into(),
        seconds: process_s - b.median_ms / 1e3,
        instructions: process_instructions().zip(rows[0].instructions).map(|(p, f)| p - f),
    });
    let (floor_s, _) = median_time(41, || Command::new(exe).arg("--version").output().map(|o| o.stdout.len()))
        .unwrap_or_else(|e| fail(&e.to_string()));
    rows.push(Row {
        key: "process-floor",
        what: "`zpb --version` process (what any process of this binary costs here: exec, loading, exit), median of 41"
            .into(),
        seconds: floor_s,
        instructions: None,
    });
    // What two cores give on this machine for work with no coupling at all: 2 × 20 baseline
    // flights on one thread and on two.
    let s0 = zpb::Scenario::embedded_default();
    let twenty = || {
        for _ in 0..20 {
            std::hint::black_box(zpb::simulate(&s0, &zpb::Strategy::None {}).map(|f| f.final_time_s))
                .unwrap_or_else(|e| fail(&e.to_string()));
        }
    };
    let (_, ceiling, _) = one_vs_two(7, || rayon::join(twenty, twenty));
    rows.push(Row {
        key: "independent-speedup",
        what: "2 × 20 independent baseline flights: speed-up on 2 threads (this machine's ceiling for parallel work)"
            .into(),
        seconds: ceiling,
        instructions: None,
    });
    let missions: Vec<Mission> = ["mission-a", "mission-b", "mission-c", "mission-d"].map(mission).into();
    // As `zpb reproduce` plans them: side by side (`plan_each`).
    let plan_all = || -> Vec<PlanResult> { plan_each(&missions, &Quiet).unwrap_or_else(|e| fail(&e.to_string())) };
    let (plan_times, plan_speedup, [plans_1, plans_2]) = one_vs_two(7, plan_all);
    if plans_1 != plans_2 {
        fail("the plans of missions A–D differ between 1 and 2 threads");
    }
    let flights: usize = plans_1.iter().map(|p| p.evaluations).sum();
    for (i, (key, threads)) in [("plan-abcd-1", 1), ("plan-abcd-2", 2)].into_iter().enumerate() {
        rows.push(Row {
            key,
            what: format!("plan missions A–D ({flights} flights), median of 7, {threads} thread(s)"),
            seconds: plan_times[i],
            instructions: (i == 0).then(|| per_unit("plan-a", 0, 1).map(|x| x * 4.0)).flatten(),
        });
    }
    // Ten plans in a row per timing (one takes tens of milliseconds).
    let ten = || {
        let mut last = plan(&missions[0], &Quiet);
        for _ in 1..10 {
            last = plan(&missions[0], &Quiet);
        }
        last.unwrap_or_else(|e| fail(&e.to_string()))
    };
    let (_, alone_speedup, [alone_1, alone_2]) = one_vs_two(7, ten);
    rows.push(Row {
        key: "plan-a-speedup",
        what: format!(
            "plan Mission A alone (10 plans in a row): speed-up on 2 threads (same plan: {})",
            alone_1 == alone_2
        ),
        seconds: alone_speedup,
        instructions: None,
    });
    rows.push(Row {
        key: "plan-speedup",
        what: format!("plan missions A–D: speed-up on 2 threads (same plans: {})", plans_1 == plans_2),
        seconds: plan_speedup,
        instructions: None,
    });
    let m = mission("mission-a");
    let strategy = plan(&m, &Quiet).unwrap_or_else(|e| fail(&e.to_string())).strategy;
    let t0 = Instant::now();
    zpb::monte_carlo(&m, &strategy, m.dispersions(), 1000, 1, &Quiet).unwrap_or_else(|e| fail(&e.to_string()));
    rows.push(Row {
        key: "montecarlo-1000",
        what: "Monte Carlo of Mission A's plan, 1000 runs, all threads (instructions per run)".into(),
        seconds: t0.elapsed().as_secs_f64(),
        instructions: per_unit("montecarlo", 10, 20),
    });
    // Issue 21's target at 180 s latency: no run leaves the airspace without termination.
    let m = mission("mission-a-latency180");
    // The mission file's controller as written (its `robust.controller`), as a strategy.
    let file: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{ROOT}/strategies/mission-a-latency180.json"))
            .unwrap_or_else(|e| fail(&e.to_string())),
    )
    .unwrap_or_else(|e| fail(&e.to_string()));
    let mut controller = file["robust"]["controller"].clone();
    controller["kind"] = "closed_loop".into();
    let strategy = zpb::Strategy::from_value(controller).unwrap_or_else(|e| fail(&e.to_string()));
    let t0 = Instant::now();
    let r = zpb::monte_carlo(&m, &strategy, m.dispersions(), 1000, 11, &Quiet).unwrap_or_else(|e| fail(&e.to_string()));
    let seconds = t0.elapsed().as_secs_f64();
    let out_untermed = r
        .results
        .iter()
        .filter(|x| x.airspace_clearance_km < 0.0 && x.outcome != zpb::FlightOutcome::Terminated)
        .count();
    let terminated = r.results.iter().filter(|x| x.outcome == zpb::FlightOutcome::Terminated).count();
    rows.push(Row {
        key: "montecarlo-latency180",
        what: format!(
            "Monte Carlo of mission-a-latency180's predictive law as written (180 s latency), 1000 runs, seed 11, all threads: {out_untermed} runs left the airspace without termination, {terminated} terminated, P(success) {:.3}",
            r.chance.as_ref().map_or(f64::NAN, |c| c.success_probability)
        ),
        seconds,
        instructions: None,
    });
    let (s, _) = median_time(5, || zpb::Scenario::from_path(format!("{ROOT}/scenarios/gfs-2011-01-15.json")))
        .unwrap_or_else(|e| fail(&e.to_string()));
    rows.push(Row {
        key: "gfs-load",
        what: "GFS scenario load (3.8 MB GRIB2), median of 5".into(),
        seconds: s,
        instructions: per_unit("gfs-load", 0, 1),
    });
    rows.extend(ensemble_rows());
    let (tel, sc, strategy) = track_telemetry();
    let t0 = Instant::now();
    let telemetry = zpb::Telemetry::from_text(&tel, "bench").unwrap_or_else(|e| fail(&e.to_string()));
    let tracked =
        zpb::track(&sc, &strategy, &telemetry, &zpb::TrackOptions::default()).unwrap_or_else(|e| fail(&e.to_string()));
    rows.push(Row {
        key: "track-2h",
        what: format!(
            "`zpb track` on 2 h of 1 Hz telemetry ({} points, Mission A's strategy, a truth 4 kg lighter): read, fit ({} flights), prediction and a {}-run footprint, all threads",
            telemetry.points().len(),
            tracked.report.fit.evaluations,
            tracked.report.footprint.runs
        ),
        seconds: t0.elapsed().as_secs_f64(),
        instructions: None,
    });
    let robust = mission("mission-a-robust");
    let mut robust_plans = Vec::new();
    for threads in [1, 2] {
        let t0 = Instant::now();
        let p = on_threads(threads, || zpb::plan_robust(&robust, &Quiet)).unwrap_or_else(|e| fail(&e.to_string()));
        robust_plans.push((t0.elapsed().as_secs_f64(), p));
    }
    for (i, threads) in [1, 2].into_iter().enumerate() {
        rows.push(Row {
            key: ["robust-a-1", "robust-a-2"][i],
            what: format!(
                "robust plan of Mission A with its {}-run validation, {threads} thread(s)",
                robust_plans[i].1.validation.runs
            ),
            seconds: robust_plans[i].0,
            instructions: None,
        });
    }
    // The slowest robust mission: West, its float time free with the gains.
    let west = mission("mission-west-robust");
    let t0 = Instant::now();
    let p = zpb::plan_robust(&west, &Quiet).unwrap_or_else(|e| fail(&e.to_string()));
    rows.push(Row {
        key: "robust-west-2",
        what: format!(
            "robust plan of Mission West (float time free) with its {}-run validation, all threads ({} planner flights)",
            p.validation.runs, p.plan.evaluations
        ),
        seconds: t0.elapsed().as_secs_f64(),
        instructions: None,
    });
    rows.push(Row {
        key: "robust-speedup",
        what: format!("robust plan: speed-up on 2 threads (same plan: {})", robust_plans[0].1 == robust_plans[1].1),
        seconds: robust_plans[0].0 / robust_plans[1].0,
        instructions: None,
    });
    rows
}

/// A scenario of `n` ensemble members in `dir` (the shipped GFS file's global grid, each member
/// rewritten by zpb's GRIB2 writer with its winds shifted by its number in m/s); its path.
fn ensemble_scenario(dir: &Path, n: u8) -> String {
    use zpb::ensemble::{member_file, MemberRecipe};
    let source = format!("{ROOT}/scenarios/data/gfs-2p5deg-2011011012-f120.grib2");
    let bytes = std::fs::read(&source).unwrap_or_else(|e| fail(&e.to_string()));
    let mut members = Vec::new();
    for k in 0..n {
        let name = format!("member-{k:02}.grib2");
        if !dir.join(&name).exists() {
            let recipe = MemberRecipe {
                number: k,
                members: n,
                south_deg: -90.0,
                north_deg: 90.0,
                west_deg: 0.0,
                east_deg: 357.5,
                shift_east_m_s: f64::from(k),
                shift_north_m_s: 0.0,
            };
            let file = member_file(&source, &bytes, &recipe).unwrap_or_else(|e| fail(&e.to_string()));
            std::fs::write(dir.join(&name), file).unwrap_or_else(|e| fail(&e.to_string()));
        }
        members.push(serde_json::json!({"number": k, "paths": [name]}));
    }
    let mut s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{ROOT}/scenarios/gfs-2011-01-15.json"))
            .unwrap_or_else(|e| fail(&e.to_string())),
    )
    .unwrap_or_else(|e| fail(&e.to_string()));
    let block = serde_json::json!({"kind": "ensemble", "members": members, "outside_time": "hold"});
    s["atmosphere"] = block.clone();
    s["wind"] = block;
    let path = dir.join(format!("ensemble-{n}.json"));
    std::fs::write(&path, s.to_string()).unwrap_or_else(|e| fail(&e.to_string()));
    path.to_string_lossy().into_owned()
}

/// Loading an ensemble (issue 23 item 5: 31 members in at most 10× one member's time): every
/// member's files read and checked, the member flown unpacked; and every member unpacked.
fn ensemble_rows() -> Vec<Row> {
    let dir = std::env::temp_dir().join(format!("zpb-bench-ensemble-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| fail(&e.to_string()));
    let (one, all) = (ensemble_scenario(&dir, 1), ensemble_scenario(&dir, 31));
    let load = |p: &str| zpb::Scenario::from_path(p).unwrap_or_else(|e| fail(&e.to_string()));
    let (t1, _) = median_time(5, || Ok::<_, zpb::ZpbError>(load(&one))).unwrap_or_else(|e| fail(&e.to_string()));
    let (t31, _) = median_time(5, || Ok::<_, zpb::ZpbError>(load(&all))).unwrap_or_else(|e| fail(&e.to_string()));
    let (t31_all, _) = median_time(3, || {
        zpb::bench::unpack_ensemble(&load(&all));
        Ok::<_, zpb::ZpbError>(())
    })
    .unwrap_or_else(|e| fail(&e.to_string()));
    let _ = std::fs::remove_dir_all(&dir);
    let size = "global 2.5°, 26 levels, simple packing, 2.2 MB each";
    vec![
        Row {
            key: "ensemble-1-load",
            what: format!("ensemble scenario load, 1 member ({size}), median of 5"),
            seconds: t1,
            instructions: None,
        },
        Row {
            key: "ensemble-31-load",
            what: "ensemble scenario load, 31 members (each read and checked, the one flown unpacked), median of 5"
                .into(),
            seconds: t31,
            instructions: None,
        },
        Row {
            key: "ensemble-31-load-ratio",
            what: "ensemble: 31-member load over the 1-member load (target ≤ 10×)".into(),
            seconds: t31 / t1,
            instructions: None,
        },
        Row {
            key: "ensemble-31-unpacked",
            what: "ensemble scenario load, 31 members, all unpacked (members in parallel), median of 3".into(),
            seconds: t31_all,
            instructions: None,
        },
    ]
}

fn ratio(new: Option<f64>, old: Option<f64>) -> String {
    match (new, old) {
        (Some(n), Some(o)) if o > 0.0 => format!("{:.2}", n / o),
        _ => "—".into(),
    }
}

fn render(rows: &[Row], previous: &BTreeMap<String, serde_json::Value>, run_s: f64) -> (String, String) {
    let prev = |k: &str, f: &str| previous.get(k).and_then(|v| v.get(f)).and_then(serde_json::Value::as_f64);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut md = format!(
        "# Benchmarks\n\nRegenerated by `cargo bench --bench table -- --out results/bench` (this run: {run_s:.0} s on {cores} \
         cores; instruction counts need valgrind). Times are wall times on the machine that ran it (a speed-up is \
         the median ratio of rounds that time one thread and then two, so that both see the same load); \
         wall times move by tens of per cent between runs on a shared machine, instruction counts do not; instructions are counted by callgrind on one thread and exclude \
         start-up. \"ratio\" is this run over the previous table's `bench.json`.\n\n\
         | what | time | ratio | instructions | ratio |\n|---|---:|---:|---:|---:|\n",
    );
    let mut json = serde_json::Map::new();
    for r in rows {
        let time = if r.key.ends_with("speedup") || r.key.ends_with("ratio") {
            format!("{:.2}×", r.seconds)
        } else if r.seconds < 1.0 {
            format!("{:.2} ms", r.seconds * 1e3)
        } else {
            format!("{:.2} s", r.seconds)
        };
        let ins = r.instructions.map_or("n/a".into(), |i| format!("{:.1} M", i / 1e6));
        md.push_str(&format!(
            "| {} | {time} | {} | {ins} | {} |\n",
            r.what,
            ratio(Some(r.seconds), prev(r.key, "seconds")),
            ratio(r.instructions, prev(r.key, "instructions"))
        ));
        json.insert(
            r.key.into(),
            serde_json::json!({"what": r.what, "seconds": r.seconds, "instructions": r.instructions}),
        );
    }
    (md, serde_json::to_string_pretty(&serde_json::Value::Object(json)).unwrap_or_default() + "\n")
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| args.iter().position(|a| a == flag).and_then(|i| args.get(i + 1)).cloned();
    if let Some(name) = value("--workload") {
        let count = value("--count").map_or(1, |c| c.parse().unwrap_or_else(|_| fail("--count takes a whole number")));
        workload(&name, count);
        return;
    }
    if !args.iter().any(|a| a == "--bench") && value("--out").is_none() {
        // `cargo test --benches` runs this without `--bench`: nothing to time.
        return;
    }
    // `--only ensemble`: the ensemble rows alone (printed, or written with --out).
    let started = Instant::now();
    let rows = match value("--only").as_deref() {
        None => measure(),
        Some("ensemble") => ensemble_rows(),
        Some(other) => fail(&format!("--only {other}: the only group is `ensemble`")),
    };
    // cargo runs a bench in its package's folder (cli/): a relative --out is taken from the
    // workspace root, where results/ is.
    let out = value("--out").map(|d| Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(d));
    let previous: BTreeMap<String, serde_json::Value> = out
        .as_deref()
        .and_then(|d| std::fs::read_to_string(d.join("bench.json")).ok())
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default();
    let (mut md, json) = render(&rows, &previous, started.elapsed().as_secs_f64());
    // The serve crate's load test writes its rows beside this table (`cargo bench -p zpb-serve --bench
    // load -- --out results/bench`, run before this one): they join the table, measured by that run.
    if let Some(serve_rows) = out.as_deref().and_then(|d| std::fs::read_to_string(d.join("serve-load.md")).ok()) {
        md.push_str(&serve_rows);
        md.push_str("\nThe `zpb serve` rows come from `cargo bench -p zpb-serve --bench load -- --out results/bench` (its `serve-load.md` and `serve-load.json`), run before this table.\n");
    }
    match out {
        Some(dir) => {
            // (`write_file` creates the folder.)
            let write = |dir: &Path| -> Result<(), zpb::ZpbError> {
                zpb::output::write_file(dir, "README.md", &md)?;
                zpb::output::write_file(dir, "bench.json", &json)
            };
            write(&dir).unwrap_or_else(|e| fail(&e.to_string()));
            println!("wrote {}", dir.join("README.md").display());
        }
        None => print!("{md}"),
    }
}

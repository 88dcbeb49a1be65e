//! Every KML zpb writes validates against the KML 2.2 schema (OGC 07-147r2) and Google's gx
//! extension schema (`tests/data/schemas/`, README there), with `xmllint --schema` (Debian's
//! libxml2-utils; `.ci/run` installs it when missing). The schema fixes the order of a Placemark's
//! children (name, visibility, description, TimeStamp, styleUrl, geometry): KML written out of that
//! order (as before issue 24, `TimeStamp` before `description`) fails here.

use crate::analysis::sweeps::{self, SweepLanding};
use crate::config::mission::Mission;
use crate::output::{maps, Series, TrackKind};
use crate::{fly, Strategy};
use std::path::{Path, PathBuf};

fn schema() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/schemas/kml22gx.xsd")
}

/// Validates `kml` (written to `name` in a scratch folder); panics with xmllint's complaint.
fn validate(name: &str, kml: &str) {
    let dir = std::env::temp_dir().join(format!("zpb-kml-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(name);
    std::fs::write(&file, kml).unwrap();
    let out = std::process::Command::new("xmllint")
        .args(["--noout", "--schema"])
        .arg(schema())
        .arg(&file)
        .output()
        .expect("xmllint (Debian's libxml2-utils) is needed to validate KML");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && err.contains("validates"), "{name} is not valid KML 2.2:\n{err}");
}

#[test]
fn a_misordered_placemark_fails_the_schema() {
    // The check can fail: description after TimeStamp is against the schema's sequence.
    let bad = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\"><Document><Placemark><name>x</name><TimeStamp><when>2019-08-08T16:00:00Z</when></TimeStamp><description>d</description><Point><coordinates>105,39,0</coordinates></Point></Placemark></Document></kml>\n";
    let r = std::panic::catch_unwind(|| validate("bad.kml", bad));
    assert!(r.is_err(), "xmllint accepted a misordered Placemark");
}

#[test]
fn flights_montecarlo_and_sweep_kml_validate_against_kml_2_2() {
    let m = Mission::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/strategies/mission-a.json")).unwrap();
    let s = Strategy::Paper { float_duration_s: 1800.0, ballast_drop_altitude_m: 10_000.0, ballast_rate_kg_s: 1.0 };
    let (planned, _) = fly(&m.scenario, &s).unwrap();
    let (free, _) = fly(&m.scenario, &Strategy::None {}).unwrap();
    let series = [
        Series { label: "planned".into(), scenario: &m.scenario, flight: &planned, kind: TrackKind::Planned },
        Series {
            label: "uncontrolled <&>".into(),
            scenario: &m.scenario,
            flight: &free,
            kind: TrackKind::Uncontrolled,
        },
    ];
    let kml = maps::kml("mission-a", &series, Some(m.airspace()), None);
    assert!(kml.contains("#track-planned") && kml.contains("#track-uncontrolled"));
    validate("trajectory.kml", &kml);
    // A Monte Carlo: a folder and style per outcome cluster, every landing a placemark.
    let r = crate::analysis::montecarlo::run(
        &m,
        &s,
        &crate::config::dispersions::Dispersions::default(),
        12,
        5,
        &crate::progress::Quiet,
    )
    .unwrap();
    validate("footprint.kml", &maps::kml("Monte Carlo", &series[..1], Some(m.airspace()), Some(&r)));
    // Sweep landings: a judged launch window (go/no-go styles, the airspace) and cases coloured one
    // each (a helium sweep), and a case that did not land.
    let t0 = m.scenario().launch_time();
    let window = sweeps::launch_window(&m, &[t0, t0.plus_seconds(6.0 * 3600.0)], &crate::progress::Quiet).unwrap();
    validate(
        "window-landings.kml",
        &maps::sweep_landings_kml(&window.title, m.scenario.launch_deg(), &window.landings, Some(m.airspace())),
    );
    let (helium, _) =
        sweeps::helium(&m.scenario, &[626.0, 726.0], &Strategy::None {}, &crate::progress::Quiet).unwrap();
    let mut landings = helium.landings.clone();
    landings.push(SweepLanding { lat_deg: None, lon_deg: None, ..landings[0].clone() });
    validate("helium-landings.kml", &maps::sweep_landings_kml("helium", m.scenario.launch_deg(), &landings, None));
}

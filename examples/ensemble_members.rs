//! Writes the members of `scenarios/ensemble-example.json` (`scenarios/data/ensemble/`): the shipped
//! GFS forecast (`scenarios/data/gfs-2p5deg-2011011012-f120.grib2`) cut to 30–50° N, 90–130° E, as
//! the control (member 0) and as four perturbed members whose winds are shifted by 2.5 m/s towards
//! the east, west, north and south, at every level. A made-up ensemble of known spread (a real one
//! comes from `zpb weather fetch --model gefs`): each member's landing moves from the control's by
//! about its shift times the flight time. Run from the repository root:
//! `cargo run --release --example ensemble_members`.

use zpb::ensemble::{member_file, MemberRecipe};

/// (number, shift east, shift north) of each member, m/s.
const MEMBERS: [(u8, f64, f64); 5] = [(0, 0.0, 0.0), (1, 2.5, 0.0), (2, -2.5, 0.0), (3, 0.0, 2.5), (4, 0.0, -2.5)];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let source = "scenarios/data/gfs-2p5deg-2011011012-f120.grib2";
    let bytes = std::fs::read(source)?;
    std::fs::create_dir_all("scenarios/data/ensemble")?;
    for (number, east, north) in MEMBERS {
        let recipe = MemberRecipe {
            number,
            members: MEMBERS.len() as u8,
            south_deg: 30.0,
            north_deg: 50.0,
            west_deg: 90.0,
            east_deg: 130.0,
            shift_east_m_s: east,
            shift_north_m_s: north,
        };
        let out = format!("scenarios/data/ensemble/member-{number:02}.grib2");
        std::fs::write(&out, member_file(source, &bytes, &recipe)?)?;
        println!("{out}: member {number}, winds shifted {east:+} m/s east, {north:+} m/s north");
    }
    Ok(())
}

use std::io::Write;
use std::path::PathBuf;

use anyhow::Result;
use styledb::posture::{FIELDS, column_names};

use crate::common::{KeyList, prepare};

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb posture walk.bvh --csv > posture.csv")]
pub struct Args {
    /// The BVH file.
    file: PathBuf,
    /// CSV: a header row, then one row per frame (54 posture columns, contact flags per foot,
    /// a keytime marker).
    #[arg(long)]
    csv: bool,
    /// Keytimes (frame numbers, e.g. 0,14,29); else the sidecar, else automatic.
    #[arg(long, value_name = "LIST")]
    keys: Option<KeyList>,
    /// A rig file overriding joint roles.
    #[arg(long, value_name = "FILE")]
    rig: Option<PathBuf>,
    #[command(flatten)]
    pub talk: crate::common::Quiet,
}

pub fn run(args: Args) -> Result<()> {
    crate::common::set_quiet(args.talk.quiet);
    let analysed = prepare(&args.file, args.keys.as_ref(), args.rig.as_ref())?;
    let keys = analysed.keys();
    let contacts = &analysed.analysis.contacts;
    let t = &analysed.analysis.track;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let flag = |b: bool| if b { 1 } else { 0 };
    if args.csv {
        let mut header = vec!["frame".to_string()];
        header.extend(column_names());
        header.extend(["contact_left", "contact_right", "keytime"].map(String::from));
        writeln!(out, "{}", header.join(","))?;
        for (f, p) in t.postures.iter().enumerate() {
            let mut row = vec![f.to_string()];
            row.extend(p.iter().map(|v| format!("{v:.6}")));
            row.push(flag(contacts.feet[0][f]).to_string());
            row.push(flag(contacts.feet[1][f]).to_string());
            row.push(flag(keys.contains(&f)).to_string());
            writeln!(out, "{}", row.join(","))?;
        }
    } else {
        writeln!(
            out,
            "{}: {} frames, leg length {:.3}, arm length {:.3}, keytimes {keys:?} ({})",
            args.file.display(),
            t.postures.len(),
            t.body.leg_length,
            t.body.arm_length,
            crate::common::key_source(&analysed.key_source)
        )?;
        writeln!(
            out,
            "fields (x left, y up, z forward; positions in limb lengths, rotations as rotation vectors in radians):"
        )?;
        for (k, field) in FIELDS.iter().enumerate() {
            writeln!(
                out,
                "  f{k:<2} {} [{}..{}]",
                field.name(),
                field.start(),
                field.start() + 3
            )?;
        }
        for (f, p) in t.postures.iter().enumerate() {
            let mark = if keys.contains(&f) { "K" } else { " " };
            let contact = format!(
                "{}{}",
                if contacts.feet[0][f] { "L" } else { "." },
                if contacts.feet[1][f] { "R" } else { "." }
            );
            let fields: Vec<String> = FIELDS
                .iter()
                .map(|&fd| {
                    let v = p.get(fd);
                    format!("{:+.3} {:+.3} {:+.3}", v.x, v.y, v.z)
                })
                .collect();
            writeln!(out, "{f:>5} {mark} {contact} | {}", fields.join(" | "))?;
        }
    }
    out.flush()?;
    Ok(())
}

use std::path::PathBuf;

use anyhow::Result;
use styledb::library::validate::printable;
use styledb::roles::RigFile;

use crate::common::load;

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb rig take.bvh --write rig.toml")]
pub struct Args {
    /// The BVH file whose skeleton to map.
    file: PathBuf,
    /// A rig file (TOML, or JSON if it ends in .json) whose roles override what is found.
    #[arg(long, value_name = "FILE")]
    rig: Option<PathBuf>,
    /// Write the roles found as a rig file template (TOML) to edit and pass back with --rig.
    #[arg(long, value_name = "FILE")]
    write: Option<PathBuf>,
    /// Print the roles as JSON (role → joint name).
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Result<()> {
    let (motion, roles, _) = load(&args.file, args.rig.as_ref())?;
    let named = roles.named(&motion.skeleton);
    if args.json {
        let map: serde_json::Map<String, serde_json::Value> = named
            .iter()
            .map(|(role, joint)| (role.clone(), joint.clone().into()))
            .collect();
        outln!("{}", serde_json::to_string_pretty(&map)?)?;
    } else {
        outln!("{}", printable(&args.file.display().to_string()))?;
        for (role, joint) in &named {
            let key = role.split(' ').next_back().unwrap_or(role);
            let how = roles
                .found_by
                .get(role)
                .or_else(|| roles.found_by.get(key))
                .map(String::as_str)
                .unwrap_or("hierarchy");
            outln!("  {role:<16} {:<28} ({how})", printable(joint))?;
        }
    }
    if let Some(path) = &args.write {
        let template = RigFile::from_roles(&roles, &motion.skeleton);
        let text = format!(
            "# Joint roles for {}: edit any line and pass this file with --rig.\n{}",
            args.file.display(),
            template.to_toml()
        );
        crate::output::write_file_and_say(path, text.as_bytes())?;
    }
    Ok(())
}

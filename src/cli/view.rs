//! `screwbatch view`: a study's folder as one self-contained 3D page (`io::view`).

use std::path::PathBuf;

use clap::Args;

use screwbatch::Result;
use screwbatch::io::view::{View, check_folder};

#[derive(Args)]
pub struct ViewArgs {
    /// A workspace study's, a capability map's or a placement's folder.
    dir: PathBuf,
    /// The robot whose link frames to draw (default: the built-in the folder names).
    #[arg(long)]
    robot: Option<String>,
    /// The tip link of --robot.
    #[arg(long, requires = "robot")]
    tip: Option<String>,
    /// The page (default DIR/view.html).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(args: ViewArgs) -> Result<()> {
    check_folder(&args.dir)?;
    let out = args.out.clone().unwrap_or_else(|| args.dir.join("view.html"));
    // Inside the study's folder the page is its view.html: never one of the study's own files.
    let inside = out.parent().is_some_and(|p| p.canonicalize().ok() == args.dir.canonicalize().ok());
    if inside && out.file_name() != Some(std::ffi::OsStr::new("view.html")) {
        return Err(screwbatch::Error::Usage(format!(
            "--out {}: inside the study's folder the page is its view.html; name a file elsewhere",
            out.display()
        )));
    }
    let chain = args.robot.as_deref().map(|r| screwbatch::model::load(r, args.tip.as_deref())).transpose()?;
    let view = View::of_folder(&args.dir, chain.as_ref())?;
    view.write(&out)?;
    for note in &view.notes {
        tell!("note: {note}");
    }
    say!(
        "{} voxels, {} frames, {} candidates, {} tasks; wrote {} (open it in any browser)",
        view.centres.len() / 3,
        view.frames.len(),
        view.candidates.len(),
        view.tasks.len(),
        out.display()
    );
    Ok(())
}

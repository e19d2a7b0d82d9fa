//! The 3D view of a study's folder (`screwbatch view`, `sb.view`): one self-contained HTML page,
//! three.js inlined (`assets/three/`, MIT), that draws a workspace study's or a capability map's
//! voxels as instanced cubes coloured by a chosen measure (with a colour bar, a threshold and a
//! slicing plane), the robot's link frames at its home pose, and a placement's candidates as
//! arrows coloured by score beside its task poses. The page's script is `assets/view/view.js`;
//! it writes what it drew into the page (`#voxel-count` and the other counts), and every error
//! into `#errors`.

use std::path::Path;

use serde_json::{Value, json};

use super::npy;
use super::summary::SummaryFile;
use crate::error::{Error, Result};
use crate::lie::Pose;

const TEMPLATE: &str = include_str!("../../assets/view/view.html");
const SCRIPT: &str = include_str!("../../assets/view/view.js");
const THREE: &str = include_str!("../../assets/three/three.module.min.js");

/// The most placement candidates the page draws: the best, in order (the page says how many of
/// how many).
pub const MAX_ARROWS: usize = 5000;
/// The most task poses the page draws.
pub const MAX_TASKS: usize = 20_000;

/// What a page shows.
#[derive(Clone, Debug, Default)]
pub struct View {
    pub title: String,
    /// The voxels' edge, metres.
    pub voxel: f64,
    /// The voxels' centres (`3 V`), and each measure by name (`V` values; NaN drawn grey).
    pub centres: Vec<f32>,
    pub measures: Vec<(String, Vec<f32>)>,
    /// The robot's link frames.
    pub frames: Vec<Pose>,
    /// The candidates drawn and their scores.
    pub candidates: Vec<(Pose, f64)>,
    pub tasks: Vec<Pose>,
    /// What the page says beside the counts: what it left out, and why.
    pub notes: Vec<String>,
}

/// Base64 of little-endian f32s.
fn base64(values: &[f32]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = u32::from(b[0]) << 16 | u32::from(b[1]) << 8 | u32::from(b[2]);
        for k in 0..4 {
            out.push(if k <= chunk.len() { ABC[(n >> (18 - 6 * k) & 63) as usize] as char } else { '=' });
        }
    }
    out
}

fn row_major(h: &Pose) -> Vec<f64> {
    h.to_matrix().transpose().as_slice().to_vec()
}

/// Text safe inside the page's HTML.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// `template` with each of its placeholders, in the order they stand in it, replaced by its
/// value: a value is never searched for placeholders (a robot named `VIEW_DATA` stays its name).
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out = String::with_capacity(template.len() + values.iter().map(|(_, v)| v.len()).sum::<usize>());
    let mut rest = template;
    for (marker, value) in values {
        let at = rest.find(marker).expect("the template's placeholders, in order");
        out.push_str(&rest[..at]);
        out.push_str(value);
        rest = &rest[at + marker.len()..];
    }
    out.push_str(rest);
    out
}

impl View {
    /// The page.
    ///
    /// ```
    /// let view = screwbatch::io::view::View { title: "a <test>".into(), voxel: 0.1, ..Default::default() };
    /// let html = view.html();
    /// assert!(html.starts_with("<!doctype html>") && html.contains("<title>a &lt;test&gt;</title>"));
    /// assert!(!html.contains("THREE_SOURCE")); // three.js inlined: no network
    /// ```
    pub fn html(&self) -> String {
        let voxels = (!self.measures.is_empty()).then(|| {
            let measures: serde_json::Map<String, Value> =
                self.measures.iter().map(|(k, v)| (k.clone(), Value::String(base64(v)))).collect();
            json!({ "centres": base64(&self.centres), "measures": measures, "default": self.measures[0].0 })
        });
        let reach = self.frames.iter().map(|f| f.p.norm()).fold(0.0, f64::max);
        let data = json!({
            "title": self.title,
            "voxel": self.voxel,
            "reach": reach,
            "voxels": voxels,
            "frames": self.frames.iter().map(row_major).collect::<Vec<_>>(),
            "candidates": (!self.candidates.is_empty()).then(|| json!({
                "poses": self.candidates.iter().map(|(p, _)| row_major(p)).collect::<Vec<_>>(),
                "score": self.candidates.iter().map(|(_, s)| *s).collect::<Vec<_>>(),
            })),
            "tasks": self.tasks.iter().map(row_major).collect::<Vec<_>>(),
            "notes": self.notes,
        });
        // No `<` in the data can close or open a tag: JSON writes it `\u003c` in its strings, the
        // only place it can stand.
        let data = data.to_string().replace('<', "\\u003c");
        let title = escape(&self.title);
        let three = THREE.replace("</script", "<\\/script");
        fill(
            TEMPLATE,
            &[
                ("TITLE", &title),
                ("TITLE", &title),
                ("THREE_SOURCE", &three),
                ("VIEW_DATA", &data),
                ("VIEW_SCRIPT", SCRIPT),
            ],
        )
    }

    /// The view of a study's folder: a workspace study's (its voxels by manipulability and
    /// count), a capability map's (by D, direction coverage and count) or a placement's (its
    /// best candidates and its tasks). The robot's frames are `robot`'s at its home pose, else
    /// those of the built-in the summary names (at the best base, for a placement); without
    /// either the page says so.
    pub fn of_folder(dir: &Path, robot: Option<&crate::Chain>) -> Result<View> {
        let file = SummaryFile::read(dir, "a study's")?;
        let view = if file.json.get("kind").and_then(|k| k.as_str()) == Some("placement") {
            let path = dir.join("scores.npy");
            let scores = npy::read(&path)?;
            let (_, cols) = scores.expect_2d(&path, "a placement's scores", None)?;
            if cols < 6 {
                return Err(file.bad(format!("scores.npy has {cols} columns: a placement's have 6 or 7")));
            }
            let candidates = npy::read_poses(&dir.join("candidates.npy"), "candidate bases")?;
            let tasks = npy::read_poses(&dir.join("tasks.npy"), "task poses")?;
            let poses: Vec<Pose> = candidates.iter().collect();
            let score: Vec<[f64; 3]> = scores.data.chunks_exact(cols).map(|r| [r[3], r[4], r[5]]).collect();
            Self::of_placement(&file.json, &poses, &score, &tasks.iter().collect::<Vec<_>>(), robot)
                .map_err(|e| Error::Format { path: dir.into(), message: e.to_string() })?
        } else if file.json.get("orientations").is_some() {
            let (map, _) = super::maps::read_capability(dir)?;
            Self::of_capability(&file.json, &map, robot)
        } else if file.json.get("manipulability").is_some() {
            let path = dir.join("voxels.npy");
            let table = npy::read(&path)?;
            table.expect_2d(
                &path,
                "a voxel table",
                Some(crate::studies::workspace::Workspace::VOXEL_COLUMNS.len()),
            )?;
            Self::of_workspace(&file.json, &table.data, robot)
                .map_err(|e| Error::Format { path: dir.into(), message: e.to_string() })?
        } else {
            return Err(file.bad(
                "not a workspace study's, a capability map's or a placement's summary: give the folder one of them wrote".into(),
            ));
        };
        Ok(view)
    }

    fn noted(mut self, note: &str) -> Self {
        self.notes.push(note.into());
        self
    }

    /// The summary's robot and tip.
    fn robot_of(summary: &Value) -> (String, String) {
        let text = |k: &str| summary.get(k).and_then(|v| v.as_str()).unwrap_or("").to_string();
        (text("robot"), text("tip"))
    }

    /// The robot's link frames at its home pose, seen from `at`: `robot`'s, else the built-in
    /// the summary names; else a note that says why there are none.
    fn with_frames(mut self, summary: &Value, robot: Option<&crate::Chain>, at: Pose) -> Self {
        let (name, tip) = Self::robot_of(summary);
        let chain = match robot {
            Some(c) => Some(c.clone()),
            None => crate::studies::placement::map_robot(&name, &tip).ok(),
        };
        match chain {
            Some(c) => {
                self.frames = std::iter::once(at)
                    .chain(crate::kinematics::fk_links(&c, &vec![0.0; c.dof()]).iter().map(|f| at * *f))
                    .collect();
            }
            None => self.notes.push(format!(
                "No robot frames: '{name}' is not built in; give its file (screwbatch view --robot FILE.urdf)."
            )),
        }
        self
    }

    /// A capability map's view, by D, direction coverage and count.
    pub fn of_capability(
        summary: &Value,
        map: &crate::kinematics::capability::CapabilityMap,
        robot: Option<&crate::Chain>,
    ) -> View {
        let table = map.table();
        let cols = crate::kinematics::capability::CapabilityMap::COLUMNS.len();
        let column = |c: usize| table.chunks_exact(cols).map(|r| r[c] as f32).collect::<Vec<_>>();
        let view = View {
            title: format!("{}: capability map", Self::robot_of(summary).0),
            voxel: map.grid.voxel,
            centres: table.chunks_exact(cols).flat_map(|r| [r[4] as f32, r[5] as f32, r[6] as f32]).collect(),
            measures: vec![
                ("D".into(), column(7)),
                ("direction coverage".into(), column(8)),
                ("count".into(), column(9)),
            ],
            ..View::default()
        };
        view.with_frames(summary, robot, Pose::identity())
    }

    /// A workspace study's view from its voxel table (`Workspace::VOXEL_COLUMNS`), by
    /// manipulability and count.
    pub fn of_workspace(summary: &Value, table: &[f64], robot: Option<&crate::Chain>) -> Result<View> {
        let columns = crate::studies::workspace::Workspace::VOXEL_COLUMNS;
        let voxel = summary["grid"]["voxel"].as_f64().filter(|v| *v > 0.0 && v.is_finite());
        let Some(voxel) = voxel else {
            return Err(Error::Usage("the workspace summary has no grid.voxel".into()));
        };
        if !table.len().is_multiple_of(columns.len()) {
            return Err(Error::Usage(format!(
                "a voxel table of {} values, not rows of {}",
                table.len(),
                columns.len()
            )));
        }
        let rows = || table.chunks_exact(columns.len());
        let column = |name: &str| {
            let c = columns.iter().position(|k| *k == name).expect("a column of the table");
            rows().map(|r| r[c] as f32).collect::<Vec<_>>()
        };
        let view = View {
            title: format!("{}: workspace", Self::robot_of(summary).0),
            voxel,
            centres: rows().flat_map(|r| [r[3] as f32, r[4] as f32, r[5] as f32]).collect(),
            measures: ["max_manipulability", "mean_manipulability", "count", "max_inverse_condition"]
                .iter()
                .map(|name| (name.replace('_', " "), column(name)))
                .collect(),
            ..View::default()
        };
        Ok(view.with_frames(summary, robot, Pose::identity()))
    }

    /// A placement's view: its best candidates (by the fraction of the tasks reached, then the
    /// mean D, then the least D: `scores`, one per candidate) as arrows coloured by the fraction,
    /// its tasks, the robot at the best candidate.
    pub fn of_placement(
        summary: &Value,
        candidates: &[Pose],
        scores: &[[f64; 3]],
        tasks: &[Pose],
        robot: Option<&crate::Chain>,
    ) -> Result<View> {
        if candidates.len() != scores.len() {
            return Err(Error::Usage(format!(
                "{} rows of scores for {} candidates",
                scores.len(),
                candidates.len()
            )));
        }
        if let Some(k) = scores.iter().position(|s| !s.iter().all(|x| x.is_finite())) {
            return Err(Error::Usage(format!("candidate {k}'s scores {:?} are not finite", scores[k])));
        }
        let n = candidates.len();
        let best = summary["best"][0]["candidate"].as_u64().map(|k| k as usize).filter(|&k| k < n);
        let score: Vec<f64> = scores.iter().map(|s| s[0]).collect();
        let mut order: Vec<usize> = (0..n).collect();
        let rank = |k: usize| scores[k];
        order.sort_by(|&a, &b| {
            let (x, y) = (rank(a), rank(b));
            (y[0], y[1], y[2]).partial_cmp(&(x[0], x[1], x[2])).expect("finite").then(a.cmp(&b))
        });
        order.truncate(MAX_ARROWS);
        let mut view = View {
            title: format!("{}: placement", Self::robot_of(summary).0),
            voxel: summary["candidate_grid"]["step"].as_f64().unwrap_or(0.1),
            candidates: order.iter().map(|&k| (candidates[k], score[k])).collect(),
            tasks: tasks.iter().take(MAX_TASKS).copied().collect(),
            ..View::default()
        };
        if n > MAX_ARROWS {
            view.notes.push(format!("The {MAX_ARROWS} best of {n} candidates are drawn."));
        }
        if tasks.len() > MAX_TASKS {
            view.notes.push(format!("The first {MAX_TASKS} of {} tasks are drawn.", tasks.len()));
        }
        let at = best.map_or(Pose::identity(), |k| candidates[k]);
        let view = view.with_frames(summary, robot, at);
        Ok(match (best, view.frames.is_empty()) {
            (_, true) => view,
            (Some(_), false) => view.noted("The robot stands at the best candidate."),
            (None, false) => {
                view.noted("The summary names no best candidate: the robot stands at the origin.")
            }
        })
    }

    /// Writes the page to `path`, whole or not at all.
    pub fn write(&self, path: &Path) -> Result<()> {
        let html = self.html();
        super::write_whole(path, |w| w.write_all(html.as_bytes()))
    }
}

/// Why a folder cannot be viewed, where it is not a folder.
pub fn check_folder(dir: &Path) -> Result<()> {
    if !dir.is_dir() {
        return Err(Error::Format {
            path: dir.into(),
            message: "not a folder: give a study's folder".into(),
        });
    }
    Ok(())
}

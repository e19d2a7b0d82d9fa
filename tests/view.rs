//! The 3D view in a real browser: `screwbatch view` on a capability map's, a workspace study's
//! and a placement's folder, loaded by headless Chromium (SwiftShader's WebGL2): no errors, a
//! screenshot of more than the background, and the page's own count of what it drew equal to
//! the folder's.
//!
//! The browser is `chromium` on the path, or SCREWBATCH_TEST_BROWSER. Without one the tests fail,
//! saying how to get it, unless SCREWBATCH_TEST_SKIP_BROWSER=1 says to skip them; with CI=true
//! they fail regardless.

use std::path::{Path, PathBuf};
use std::process::Command;

fn screwbatch(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_screwbatch")).args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The browser, or `None` where the tests are to be skipped (and say so).
fn browser() -> Option<PathBuf> {
    let named = std::env::var("SCREWBATCH_TEST_BROWSER").ok().filter(|b| !b.is_empty());
    let path = named.map(PathBuf::from).or_else(|| {
        std::env::var_os("PATH")?
            .to_str()?
            .split(':')
            .map(|d| Path::new(d).join("chromium"))
            .find(|p| p.exists())
    });
    if path.is_some() {
        return path;
    }
    let what = "no browser (chromium on the path, or SCREWBATCH_TEST_BROWSER)";
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!("CI=true and {what}: the view's tests must run here");
    }
    if std::env::var("SCREWBATCH_TEST_SKIP_BROWSER").as_deref() != Ok("1") {
        panic!(
            "{what}: apt-get install -y chromium, or set SCREWBATCH_TEST_SKIP_BROWSER=1 to skip the view's tests"
        );
    }
    eprintln!("SKIPPED (SCREWBATCH_TEST_SKIP_BROWSER=1): {what}");
    None
}

/// What the browser made of a page: its DOM once the scripts ran, and a screenshot's pixels
/// (RGB rows).
struct Loaded {
    dom: String,
    pixels: Vec<[u8; 3]>,
}

fn load(browser: &Path, page: &Path, dir: &Path) -> Loaded {
    load_with(browser, page, "", dir)
}

/// [`load`] with the page's settings in its address (`#threshold=0.5&slice=z&at=0.3`).
fn load_with(browser: &Path, page: &Path, hash: &str, dir: &Path) -> Loaded {
    let url = format!("file://{}{hash}", page.canonicalize().unwrap().display());
    let flags = [
        "--headless=new",
        "--no-sandbox",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--virtual-time-budget=20000",
        "--window-size=900,700",
    ];
    let profile = format!("--user-data-dir={}", dir.join("profile").display());
    let dom = Command::new(browser).args(flags).arg(&profile).args(["--dump-dom", &url]).output().unwrap();
    assert!(dom.status.success(), "{}", String::from_utf8_lossy(&dom.stderr));
    let shot = dir.join("shot.png");
    let screenshot = format!("--screenshot={}", shot.display());
    let out = Command::new(browser).args(flags).arg(&profile).args([&screenshot, &url]).output().unwrap();
    assert!(out.status.success() && shot.exists(), "{}", String::from_utf8_lossy(&out.stderr));
    let decoder = png::Decoder::new(std::fs::File::open(&shot).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let pixels = buf[..info.buffer_size()].chunks_exact(channels).map(|p| [p[0], p[1], p[2]]).collect();
    Loaded { dom: String::from_utf8_lossy(&dom.stdout).into(), pixels }
}

impl Loaded {
    /// The text of the element with `id`.
    fn text(&self, id: &str) -> &str {
        let open = format!("id=\"{id}\">");
        let at = self.dom.find(&open).unwrap_or_else(|| panic!("no #{id} in the page")) + open.len();
        &self.dom[at..at + self.dom[at..].find('<').unwrap()]
    }

    /// The page drew, without an error, and shows more than its background and its panel.
    fn drawn(&self) {
        assert_eq!(self.text("errors").trim(), "", "the page's errors");
        assert_eq!(self.text("status"), "drawn");
        let background = [0xf4, 0xf4, 0xf4];
        let coloured = self
            .pixels
            .iter()
            .filter(|p| *p != &background && p.iter().max().unwrap() - p.iter().min().unwrap() > 40)
            .count();
        assert!(coloured > 2000, "{coloured} coloured pixels in the screenshot");
    }
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn every_kind_of_folder_in_a_real_browser() {
    let Some(browser) = browser() else { return };
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("map");
    screwbatch(&[
        "capability",
        "--robot",
        "ur5e",
        "--samples",
        "100000",
        "--max-samples",
        "100000",
        "--voxel",
        "0.1",
        "--orientations",
        "48x6",
        "--backend",
        "cpu",
        "--quiet",
        "--out",
        s(&map),
    ]);
    let said = screwbatch(&["view", s(&map)]);
    assert!(said.contains("view.html"), "{said}");
    let page = load(&browser, &map.join("view.html"), dir.path());
    page.drawn();
    let voxels = summary(&map)["reached_voxels"].as_u64().unwrap();
    assert_eq!(page.text("voxel-count"), voxels.to_string(), "every voxel of the map");
    assert_eq!(page.text("frame-count"), "8", "the UR5e's base, its six links and its tool");
    // The threshold and the slice, set in the page's address: the voxels of D ≥ 0.5, and those
    // whose centres lie at z ≤ 0.3 m.
    let table = screwbatch::io::npy::read(&map.join("reachability.npy")).unwrap();
    let rows = || table.data.chunks_exact(10);
    let dexterous = rows().filter(|r| r[7] >= 0.5).count();
    assert!(dexterous > 0 && dexterous < voxels as usize, "{dexterous} of {voxels}");
    let page = load_with(&browser, &map.join("view.html"), "#threshold=0.5", dir.path());
    page.drawn();
    assert_eq!(page.text("voxel-count"), dexterous.to_string(), "the voxels of D ≥ 0.5");
    let low = rows().filter(|r| (r[6] as f32) <= 0.3).count();
    let page = load_with(&browser, &map.join("view.html"), "#measure=count&slice=z&at=0.3", dir.path());
    page.drawn();
    assert_eq!(page.text("voxel-count"), low.to_string(), "the voxels at z ≤ 0.3 m");
    assert!(page.dom.contains("z ≤ 0.300 m"), "the page says where it slices");

    let ws = dir.path().join("ws");
    screwbatch(&[
        "workspace",
        "--robot",
        "panda",
        "--samples",
        "20000",
        "--voxel",
        "0.1",
        "--no-refine",
        "--backend",
        "cpu",
        "--quiet",
        "--out",
        s(&ws),
    ]);
    let page_path = dir.path().join("ws.html");
    screwbatch(&["view", s(&ws), "--out", s(&page_path)]);
    let page = load(&browser, &page_path, dir.path());
    page.drawn();
    let occupied = summary(&ws)["occupied_voxels"].as_u64().unwrap();
    assert_eq!(page.text("voxel-count"), occupied.to_string());

    // A placement: its candidates and tasks.
    let tasks = dir.path().join("T.npy");
    let mut t = Vec::new();
    for k in 0..5 {
        let x = 0.3 + 0.05 * f64::from(k);
        t.extend([1.0, 0.0, 0.0, x, 0.0, -1.0, 0.0, 0.1, 0.0, 0.0, -1.0, 0.3, 0.0, 0.0, 0.0, 1.0]);
    }
    screwbatch::io::npy::write(&tasks, &[5, 4, 4], &t).unwrap();
    let placed = dir.path().join("placed");
    screwbatch(&[
        "place",
        "--map",
        s(&map),
        "--tasks",
        s(&tasks),
        "--step",
        "0.2",
        "--yaws",
        "4",
        "--backend",
        "cpu",
        "--quiet",
        "--out",
        s(&placed),
    ]);
    screwbatch(&["view", s(&placed)]);
    let page = load(&browser, &placed.join("view.html"), dir.path());
    page.drawn();
    let candidates = summary(&placed)["candidates"].as_u64().unwrap();
    assert_eq!(page.text("candidate-count"), candidates.to_string());
    assert_eq!((page.text("task-count"), page.text("voxel-count")), ("5", "0"));
}

/// A folder that is not a study's is refused, naming it; a file is not a folder.
#[test]
fn what_is_not_a_study_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("summary.json"), "{}").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_screwbatch")).args(["view", s(dir.path())]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("not a workspace study's, a capability map's or a placement's"),
        "{err}"
    );
    assert!(!dir.path().join("view.html").exists());
    let file = dir.path().join("summary.json");
    let out = Command::new(env!("CARGO_BIN_EXE_screwbatch")).args(["view", s(&file)]).output().unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("not a folder"));
    // Inside a study's folder the page is its view.html, never one of the study's files.
    let out = Command::new(env!("CARGO_BIN_EXE_screwbatch"))
        .args(["view", s(dir.path()), "--out", s(&dir.path().join("summary.json"))])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("the page is its view.html"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "{}");
}

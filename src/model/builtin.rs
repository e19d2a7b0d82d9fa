//! Built-in robots that need no file. Each is a URDF compiled into the binary and read by the
//! same parser as user files; the sources of its parameters are cited at the top of each file
//! in `src/model/robots/`.

/// The built-in robot names.
pub const NAMES: [&str; 3] = ["panda", "ur5e", "iiwa14"];

/// The URDF text of a built-in robot.
pub fn urdf_source(name: &str) -> Option<&'static str> {
    match name {
        "panda" => Some(include_str!("robots/panda.urdf")),
        "ur5e" => Some(include_str!("robots/ur5e.urdf")),
        "iiwa14" => Some(include_str!("robots/iiwa14.urdf")),
        _ => None,
    }
}

/// The tip used when none is asked for: the flange or hand, not a finger.
pub fn default_tip(name: &str) -> Option<&'static str> {
    match name {
        "panda" => Some("panda_hand"),
        "ur5e" => Some("tool0"),
        "iiwa14" => Some("iiwa_link_ee"),
        _ => None,
    }
}

/// One line about each built-in, for `screwbatch info --list`.
pub fn describe(name: &str) -> &'static str {
    match name {
        "panda" => "Franka Emika Panda, 7R (tip panda_hand)",
        "ur5e" => "Universal Robots UR5e, 6R (tip tool0)",
        "iiwa14" => "KUKA LBR iiwa 14 R820, 7R (tip iiwa_link_ee)",
        _ => "",
    }
}

//! The names users give the library's choices (backends, frames, precisions, samplers,
//! algorithms, integrators): one table of spellings each, which the command line and Python read.

use crate::error::{Error, Result};

/// A choice that a user names: a backend, a Jacobian's frame, a precision, a sampler, an
/// algorithm, an integrator. Each has one table of spellings, [`Named::name`], which its
/// `FromStr` reads ([`Named::parse_name`]) and its `Display` writes, so that the command line
/// (a flag's possible values) and Python (an argument's) take the same words and list the same
/// ones when they refuse another.
///
/// ```
/// use screwbatch::names::Named;
/// use screwbatch::kinematics::Frame;
/// assert_eq!("world-aligned".parse::<Frame>()?, Frame::WorldAligned);
/// assert_eq!(Frame::Body.to_string(), "body");
/// assert_eq!(Frame::accepted(), "the frames are 'space', 'body' and 'world-aligned'");
/// let e = "tool".parse::<Frame>().unwrap_err().to_string();
/// assert_eq!(e, "frame = tool: the frames are 'space', 'body' and 'world-aligned'");
/// # Ok::<(), screwbatch::Error>(())
/// ```
pub trait Named: Copy + PartialEq + 'static {
    /// What the values are, in the plural: "backends".
    const KIND: &'static str;
    /// The argument that takes one, as the library names it in its errors ([`Error::Parameter`]).
    const ARGUMENT: &'static str;

    /// Every value, in the order that a help text lists them.
    fn all() -> &'static [Self];

    /// How it is spelled.
    fn name(self) -> &'static str;

    /// Other spellings read as it, listed nowhere (none, but where a front end's older
    /// spelling is kept).
    fn aliases(self) -> &'static [&'static str] {
        &[]
    }

    /// The spellings, in the order of [`Named::all`].
    fn names() -> Vec<&'static str> {
        Self::all().iter().map(|v| v.name()).collect()
    }

    /// What an error says of the values: "the backends are 'cpu-ref', 'cpu' and 'gpu'".
    fn accepted() -> String {
        let quoted: Vec<String> = Self::names().iter().map(|n| format!("'{n}'")).collect();
        let list = match quoted.split_last() {
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
            None => String::new(),
        };
        format!("the {} are {list}", Self::KIND)
    }

    /// The value spelled `text`; else an error that names the argument and the values.
    fn parse_name(text: &str) -> Result<Self> {
        Self::all()
            .iter()
            .copied()
            .find(|v| v.name() == text || v.aliases().contains(&text))
            .ok_or_else(|| Error::parameter(Self::ARGUMENT, text, Self::accepted()))
    }
}

/// [`Named`] for an enum with an `ALL` table and an inherent `name`, with its `FromStr` and
/// `Display` read and written by that one table: `named!(Frame, "frames", "frame")`, and
/// `aliases = f` for a function that gives a value's other spellings.
macro_rules! named {
    ($t:ty, $kind:literal, $argument:literal $(, aliases = $aliases:path)?) => {
        impl $crate::names::Named for $t {
            const KIND: &'static str = $kind;
            const ARGUMENT: &'static str = $argument;
            fn all() -> &'static [Self] {
                &<$t>::ALL
            }
            fn name(self) -> &'static str {
                <$t>::name(self)
            }
            $(fn aliases(self) -> &'static [&'static str] {
                $aliases(self)
            })?
        }

        impl std::str::FromStr for $t {
            type Err = $crate::error::Error;
            fn from_str(text: &str) -> $crate::error::Result<Self> {
                <$t as $crate::names::Named>::parse_name(text)
            }
        }

        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(<$t as $crate::names::Named>::name(*self))
            }
        }
    };
}
pub(crate) use named;

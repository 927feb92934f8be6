//! The lavapipe builds the reference reproduces bit for bit, and what differs between them.
//!
//! A [`Profile`] names one lavapipe (a Mesa release and the LLVM it JITs with) and holds, one
//! field per difference, every choice where that build computes differently from the others.
//! The reference's stages read these fields where the behaviour lives, and nowhere else is a
//! version looked at: a new Mesa is a new constant here, measured cell by cell against the
//! conformance suite. Which profile a device gets is decided once, from its
//! `VkPhysicalDeviceDriverProperties` (`crate::check::conformance::select`).

use std::fmt;

use crate::shading::ZeroTest;

/// One lavapipe build the reference follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Profile {
    /// The Mesa release, `(major, minor)`: every patch release of it.
    pub mesa: (u32, u32),
    /// The LLVM major version its llvmpipe compiles shaders with.
    pub llvm: u32,
    /// GLSL `pow`'s zero test (`lp_build_pow`: `x == 0 ? 0 : exp2(log2(x)·y)`): unordered in
    /// 22.3 (`pow(NaN, y) = 0`), ordered since (`NaN`). No vkshade shader can tell them apart
    /// (see [`ZeroTest`]); the reference follows each build all the same.
    pub pow_zero_test: ZeroTest,
}

/// Debian 12's lavapipe: Mesa 22.3.6 with LLVM 15.0.6, the build the reference was first
/// written against (`shared/research/lavapipe-conformance.md`).
pub const MESA_22_3: Profile = Profile { mesa: (22, 3), llvm: 15, pow_zero_test: ZeroTest::Unordered };

/// Debian 13's lavapipe: Mesa 25.0.7 with LLVM 19.1.7. Measured against the conformance suite
/// (all 180 cells bit for bit, with and without FMA) and read from its source and JIT IR
/// (`GALLIVM_DEBUG=ir`): the same fixed-function arithmetic (viewport, snapping, fill rule,
/// plane setup and interpolation, clipper, UNORM and sRGB encoders, resolve), the same NIR
/// lowering of vkshade's shaders (`fmul` + `fadd` for every `ffma`, `dot` as `(x + y) + z`,
/// `normalize` as three divisions, true `fdiv`) and the same `exp2`/`log2` polynomials; only
/// `pow`'s zero test changed.
pub const MESA_25_0: Profile = Profile { mesa: (25, 0), llvm: 19, pow_zero_test: ZeroTest::Ordered };

/// Every profile, oldest first.
pub const PROFILES: &[Profile] = &[MESA_22_3, MESA_25_0];

impl Default for Profile {
    /// The profile of [`crate::reference::render`]: Debian 12's.
    fn default() -> Profile {
        MESA_22_3
    }
}

impl fmt::Display for Profile {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Mesa {}.{} with LLVM {}", self.mesa.0, self.mesa.1, self.llvm)
    }
}

/// A lavapipe's version, read from its `driverInfo` (`"Mesa 22.3.6 (LLVM 15.0.6)"`,
/// `"Mesa 25.0.7-2 (LLVM 19.1.7)"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LavapipeVersion {
    /// `(major, minor, patch)`.
    pub mesa: (u32, u32, u32),
    /// The LLVM major version, if the string names one.
    pub llvm: Option<u32>,
}

impl LavapipeVersion {
    /// Parses `driverInfo`; `None` if it does not start with `Mesa X.Y`.
    pub fn parse(driver_info: &str) -> Option<LavapipeVersion> {
        let rest = driver_info.trim().strip_prefix("Mesa ")?;
        let version = rest.split_whitespace().next()?;
        let mut numbers = version.split(['.', '-']).map(|n| n.parse::<u32>().ok());
        let major = numbers.next()??;
        let minor = numbers.next()??;
        let patch = numbers.next().flatten().unwrap_or(0);
        let llvm = rest
            .split_once("LLVM ")
            .and_then(|(_, v)| v.split(|c: char| !c.is_ascii_digit()).next())
            .and_then(|m| m.parse().ok());
        Some(LavapipeVersion { mesa: (major, minor, patch), llvm })
    }

    /// The profile measured on this build, if there is one: same Mesa release, same LLVM.
    pub fn exact_profile(&self) -> Option<&'static Profile> {
        PROFILES.iter().find(|p| (self.mesa.0, self.mesa.1) == p.mesa && self.llvm == Some(p.llvm))
    }

    /// The profile to render with where none is exact: the newest not newer than this build,
    /// else the oldest.
    pub fn nearest_profile(&self) -> &'static Profile {
        let mesa = (self.mesa.0, self.mesa.1);
        PROFILES.iter().rev().find(|p| p.mesa <= mesa).unwrap_or(&PROFILES[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn driver_info_strings_parse() {
        let debian_12 = LavapipeVersion::parse("Mesa 22.3.6 (LLVM 15.0.6)").unwrap();
        assert_eq!(debian_12, LavapipeVersion { mesa: (22, 3, 6), llvm: Some(15) });
        let debian_13 = LavapipeVersion::parse("Mesa 25.0.7-2 (LLVM 19.1.7)").unwrap();
        assert_eq!(debian_13, LavapipeVersion { mesa: (25, 0, 7), llvm: Some(19) });
        let dev = LavapipeVersion::parse("Mesa 25.2.0-devel (git-1234abcd)").unwrap();
        assert_eq!(dev, LavapipeVersion { mesa: (25, 2, 0), llvm: None });
        assert_eq!(LavapipeVersion::parse("NVIDIA 550.54"), None);
        assert_eq!(LavapipeVersion::parse(""), None);
    }

    #[test]
    fn profiles_are_chosen_by_release_and_llvm() {
        let v = |s| LavapipeVersion::parse(s).unwrap();
        assert_eq!(v("Mesa 22.3.6 (LLVM 15.0.6)").exact_profile(), Some(&MESA_22_3));
        assert_eq!(v("Mesa 22.3.0 (LLVM 15.0.0)").exact_profile(), Some(&MESA_22_3));
        assert_eq!(v("Mesa 22.3.6 (LLVM 14.0.6)").exact_profile(), None, "another LLVM");
        assert_eq!(v("Mesa 25.0.7-2+deb13u1 (LLVM 19.1.7)").exact_profile(), Some(&MESA_25_0));
        assert_eq!(v("Mesa 25.0.7 (LLVM 18.1.8)").exact_profile(), None, "another LLVM");
        assert_eq!(v("Mesa 24.2.8 (LLVM 19.1.4)").exact_profile(), None);
        assert_eq!(v("Mesa 24.2.8 (LLVM 19.1.4)").nearest_profile(), &MESA_22_3);
        assert_eq!(v("Mesa 25.2.4 (LLVM 20.1.8)").nearest_profile(), &MESA_25_0);
        assert_eq!(v("Mesa 22.2.5 (LLVM 15.0.6)").nearest_profile(), &PROFILES[0]);
        assert_eq!(v("Mesa 30.0.0 (LLVM 30.0.0)").nearest_profile(), PROFILES.last().unwrap());
    }

    #[test]
    fn profiles_are_oldest_first() {
        assert!(PROFILES.windows(2).all(|w| w[0].mesa < w[1].mesa));
        assert_eq!(Profile::default(), MESA_22_3);
    }
}

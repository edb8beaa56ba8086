//! When a [`Checker`](super::Checker) may overwrite references: [`BlessPolicy`].

/// Which names are to be blessed (their references written from the actual image).
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum BlessSelection {
    /// None: compare only.
    #[default]
    None,
    /// Every name.
    All,
    /// Exactly these names.
    Names(Vec<String>),
    /// Every name that has no reference yet (`SHADE_BLESS=missing`, `--bless=missing`).
    Missing,
    /// Every name that has no reference or fails its comparison (`SHADE_BLESS=changed`,
    /// `--bless=changed`); references within the tolerance are left as they are.
    Changed,
}

/// Whether, and for which names, a [`Checker`](super::Checker) writes references.
///
/// Read from the environment by default ([`BlessPolicy::from_env`]):
/// `SHADE_BLESS=1` (or `all`, `true`) blesses every name, `SHADE_BLESS=a,b` blesses `a` and `b`,
/// `SHADE_BLESS=missing` only the names without a reference, `SHADE_BLESS=changed` those and
/// the ones that fail; unset, empty, `0` or `false` blesses none. When `CI` is set (non-empty and neither `0` nor
/// `false`), blessing is refused with [`GoldenError::BlessInCi`](super::GoldenError::BlessInCi).
///
/// ```
/// use shade::golden::BlessPolicy;
///
/// let p = BlessPolicy::from_vars(Some("sphere, cube"), None);
/// assert!(p.applies_to("cube") && !p.applies_to("torus"));
/// assert!(!p.ci);
/// assert!(BlessPolicy::from_vars(Some("1"), Some("true")).ci);
/// assert_eq!(BlessPolicy::from_vars(None, None), BlessPolicy::NEVER);
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct BlessPolicy {
    /// The names to bless.
    pub selection: BlessSelection,
    /// Running under continuous integration, where blessing is refused.
    pub ci: bool,
}

/// The environment variable naming what to bless.
pub const BLESS_ENV: &str = "SHADE_BLESS";

impl BlessPolicy {
    /// Bless nothing, not in CI.
    pub const NEVER: BlessPolicy = BlessPolicy {
        selection: BlessSelection::None,
        ci: false,
    };

    /// Bless every name, not in CI.
    pub const ALL: BlessPolicy = BlessPolicy {
        selection: BlessSelection::All,
        ci: false,
    };

    /// Bless exactly `names`, not in CI.
    pub fn names<I, S>(names: I) -> BlessPolicy
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        BlessPolicy {
            selection: BlessSelection::Names(names.into_iter().map(Into::into).collect()),
            ci: false,
        }
    }

    /// This policy with [`ci`](Self::ci) set to `ci`.
    pub fn in_ci(self, ci: bool) -> BlessPolicy {
        BlessPolicy { ci, ..self }
    }

    /// The policy from the process's `SHADE_BLESS` and `CI` variables.
    pub fn from_env() -> BlessPolicy {
        let bless = std::env::var(BLESS_ENV).ok();
        let ci = std::env::var("CI").ok();
        Self::from_vars(bless.as_deref(), ci.as_deref())
    }

    /// The policy from given values of `SHADE_BLESS` and `CI` (`None`: unset).
    pub fn from_vars(shade_bless: Option<&str>, ci: Option<&str>) -> BlessPolicy {
        let selection = match shade_bless.map(str::trim) {
            None => BlessSelection::None,
            Some(v) if v.is_empty() || v == "0" || v.eq_ignore_ascii_case("false") => {
                BlessSelection::None
            }
            Some(v)
                if v == "1" || v.eq_ignore_ascii_case("all") || v.eq_ignore_ascii_case("true") =>
            {
                BlessSelection::All
            }
            Some(v) if v.eq_ignore_ascii_case("missing") => BlessSelection::Missing,
            Some(v) if v.eq_ignore_ascii_case("changed") => BlessSelection::Changed,
            Some(v) => BlessSelection::Names(
                v.split(',')
                    .map(str::trim)
                    .filter(|s| !s.is_empty())
                    .map(str::to_owned)
                    .collect(),
            ),
        };
        let ci = ci
            .map(str::trim)
            .is_some_and(|v| !(v.is_empty() || v == "0" || v.eq_ignore_ascii_case("false")));
        BlessPolicy { selection, ci }
    }

    /// Whether `name`'s reference is to be written whatever it holds (regardless of
    /// [`ci`](Self::ci)): every name for `All`, the listed ones for `Names`. `Missing` and
    /// `Changed` depend on the comparison: [`writes`](Self::writes).
    pub fn applies_to(&self, name: &str) -> bool {
        match &self.selection {
            BlessSelection::All => true,
            BlessSelection::Names(names) => names.iter().any(|n| n == name),
            _ => false,
        }
    }

    /// Whether `name`'s reference is to be written, given whether it exists and whether the
    /// image fails it (`failing` is not looked at for a missing reference).
    #[must_use]
    pub fn writes(&self, name: &str, exists: bool, failing: bool) -> bool {
        match &self.selection {
            BlessSelection::Missing => !exists,
            BlessSelection::Changed => !exists || failing,
            _ => self.applies_to(name),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_bless_values() {
        for all in ["1", "all", "ALL", "true", " True "] {
            assert_eq!(
                BlessPolicy::from_vars(Some(all), None).selection,
                BlessSelection::All,
                "{all}"
            );
        }
        for none in ["", "0", "false", "  "] {
            assert_eq!(
                BlessPolicy::from_vars(Some(none), None).selection,
                BlessSelection::None,
                "{none:?}"
            );
        }
        let p = BlessPolicy::from_vars(Some("a, b.c,,x-1"), None);
        assert_eq!(
            p.selection,
            BlessSelection::Names(vec!["a".into(), "b.c".into(), "x-1".into()])
        );
        assert!(p.applies_to("b.c") && !p.applies_to("b"));
        assert!(!BlessPolicy::NEVER.applies_to("a"));
        let missing = BlessPolicy::from_vars(Some("missing"), None);
        assert_eq!(missing.selection, BlessSelection::Missing);
        assert!(missing.writes("a", false, false) && !missing.writes("a", true, true));
        let changed = BlessPolicy::from_vars(Some("Changed"), None);
        assert!(changed.writes("a", true, true) && !changed.writes("a", true, false));
        assert!(changed.writes("a", false, false));
        assert!(BlessPolicy::ALL.applies_to("anything"));
    }

    #[test]
    fn parses_ci_values() {
        assert!(!BlessPolicy::from_vars(None, None).ci);
        for off in ["", "0", "false", "FALSE"] {
            assert!(!BlessPolicy::from_vars(None, Some(off)).ci, "{off:?}");
        }
        for on in ["1", "true", "yes", "github"] {
            assert!(BlessPolicy::from_vars(None, Some(on)).ci, "{on:?}");
        }
        assert!(BlessPolicy::names(["x"]).in_ci(true).ci);
    }
}

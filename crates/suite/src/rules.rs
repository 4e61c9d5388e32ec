//! What changed between suite versions, in one place. A suite file names its rules
//! (`rules = "rdw-2027.3"`); a file without the key keeps the rules rdw-2027.1 and rdw-2027.2
//! were measured with, so every frozen suite still reproduces and still verifies with a newer
//! binary: the same names resolve to the same behaviour, and the same statistics are computed.

use rdw_core::{ControllerSpec, Error, Slot};

/// The rule sets a suite file can name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Rules {
    /// rdw-2027.1 and rdw-2027.2 (a file without `rules`): ranked by resets per physical
    /// 100 m, Wilcoxon exact up to 25 pairs, the rank interval a bootstrap over cells, and the
    /// names as they were (`2to1` the 180-degree turn that falls into reset storms).
    Legacy,
    /// rdw-2027.3: ranked by resets per virtual 100 m (Azmandian et al. 2015, OpenRDW,
    /// Williams et al. 2021), Wilcoxon exact up to 50 pairs (scipy's and R's switch), the rank
    /// interval a cluster bootstrap over rooms, storm-free `2to1`.
    V2027_3,
    /// rdw-2027.4 (issue 25): rdw-2027.3's rules, and cells of several users, separate rooms
    /// and moving obstacles, walked as a crowd (`Registry::crowd`), whose runs also carry
    /// the resets by cause per 100 virtual m and the fairness of the users' resets
    /// (`run::METRICS_CROWD`). A single-user cell is measured exactly as under rdw-2027.3.
    V2027_4,
}

/// The renames a legacy suite applies to the names it gives: the behaviour those names had
/// when rdw-2027.1 and rdw-2027.2 were measured, now under a name of its own. An entry with a
/// slot renames that slot's part only (`apf` is a translation, reset and curvature part, and
/// only the reset changed); one without renames the name wherever it stands (a preset, a
/// whole redirector, any part).
pub const LEGACY_NAMES: &[(Option<Slot>, &str, &str)] = &[
    // Issue 24: the 2:1 reset that ping-pongs in corners; `2to1` is storm-free since.
    (None, "2to1", "2to1-paper"),
    (None, "2:1", "2to1-paper"),
    // Issue 24: Messinger et al. 2019's proximity rate; OpenRDW2 clamped it off.
    (None, "messinger-apf", "messinger-apf-openrdw2"),
    (None, "apf-messinger", "apf-messinger-openrdw2"),
    // Issue 24: the APF reset that faced a force running into the wall at buffer 0.
    (Some(Slot::Reset), "apf", "apf-openrdw"),
];

/// `spec` with every name mapped by `f`: a whole redirector's once as itself (slot None),
/// parts by their slot.
fn map_names<'a>(
    spec: &'a ControllerSpec,
    f: impl Fn(Option<Slot>, &'a str) -> &'a str,
) -> ControllerSpec {
    match spec.whole_name() {
        Some(w) => ControllerSpec::whole(f(None, w)),
        None => {
            let name = |slot: Slot| f(Some(slot), spec.get(slot));
            ControllerSpec::parts(
                name(Slot::Translation),
                name(Slot::Reset),
                name(Slot::Curvature),
            )
        }
    }
}

impl Rules {
    /// The rules a suite file's `rules` key names (absent: `Legacy`).
    pub fn of(key: Option<&str>) -> Result<Rules, Error> {
        match key {
            None => Ok(Rules::Legacy),
            Some("rdw-2027.3") => Ok(Rules::V2027_3),
            Some("rdw-2027.4") => Ok(Rules::V2027_4),
            Some(k) => Err(Error::invalid(
                "rules",
                format!(
                    "unknown '{k}' (allowed: rdw-2027.3, rdw-2027.4, or no key for rdw-2027.1/2)"
                ),
            )),
        }
    }

    /// A name as this suite means it, in `slot` (None: a preset's or a whole redirector's
    /// name): a legacy suite's `2to1` is today's `2to1-paper`.
    pub fn resolve(self, slot: Option<Slot>, name: &str) -> &str {
        match self {
            Rules::Legacy => LEGACY_NAMES
                .iter()
                .find(|(s, old, _)| *old == name && (s.is_none() || *s == slot))
                .map_or(name, |(_, _, new)| new),
            Rules::V2027_3 | Rules::V2027_4 => name,
        }
    }

    /// The name a suite under these rules wrote for what now resolves to `name` (the inverse
    /// of `resolve`, the first rename that gives it): a legacy result's row labels stay as
    /// rdw-2027.1/2 wrote them, "(NONE, 2TO1, S2C)", so its results still verify.
    pub fn as_written(self, slot: Option<Slot>, name: &str) -> &str {
        match self {
            Rules::Legacy => LEGACY_NAMES
                .iter()
                .find(|(s, _, new)| *new == name && (s.is_none() || *s == slot))
                .map_or(name, |(_, old, _)| old),
            Rules::V2027_3 | Rules::V2027_4 => name,
        }
    }

    /// `spec` with each name as this suite means it (`resolve`, by slot).
    pub fn resolve_spec(self, spec: &ControllerSpec) -> ControllerSpec {
        map_names(spec, |slot, name| self.resolve(slot, name))
    }

    /// `spec` with each name as this suite wrote it (`as_written`, by slot).
    pub fn written_spec(self, spec: &ControllerSpec) -> ControllerSpec {
        map_names(spec, |slot, name| self.as_written(slot, name))
    }

    /// The run metric cells are ranked and tested by.
    pub fn rank_metric(self) -> &'static str {
        match self {
            Rules::Legacy => "resets_per_100m",
            Rules::V2027_3 | Rules::V2027_4 => "resets_per_100m_virtual",
        }
    }

    /// The most non-zero pairs the paired Wilcoxon test enumerates exactly
    /// (`stats::wilcoxon_with`): 25 as rdw-2027.1/2 were computed, 50 from rdw-2027.3 on
    /// (scipy.stats.wilcoxon's and R's wilcox.test's switch to the normal approximation).
    pub fn wilcoxon_exact_max(self) -> usize {
        match self {
            Rules::Legacy => crate::stats::EXACT_MAX,
            Rules::V2027_3 | Rules::V2027_4 => crate::stats::EXACT_MAX_V3,
        }
    }

    /// How the mean rank's interval resamples: `None`, cells as if independent
    /// (`stats::mean_rank_ci`, rdw-2027.1/2); `Some(k)`, rooms as clusters with every cell of
    /// a room drawn together, and no interval over fewer than k rooms
    /// (`stats::mean_rank_cluster_ci`, rdw-2027.3).
    pub fn rank_clusters(self) -> Option<usize> {
        match self {
            Rules::Legacy => None,
            Rules::V2027_3 | Rules::V2027_4 => Some(crate::stats::MIN_CLUSTERS),
        }
    }

    /// Whether runs carry the metrics rdw-2027.3 added (`resets_per_100m_virtual`,
    /// `reset_storms`); a legacy suite's runs and statistics stay as they were written.
    pub fn v3_metrics(self) -> bool {
        self >= Rules::V2027_3
    }

    /// Whether cells may hold several users, separate rooms or moving obstacles (rdw-2027.4
    /// on): rooms' `separate` and `moving`, cells' `users`.
    pub fn crowd_cells(self) -> bool {
        self >= Rules::V2027_4
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_key_is_legacy_and_an_unknown_key_names_the_field() {
        assert_eq!(Rules::of(None).unwrap(), Rules::Legacy);
        assert_eq!(Rules::of(Some("rdw-2027.3")).unwrap(), Rules::V2027_3);
        let e = Rules::of(Some("rdw-2099")).unwrap_err().to_string();
        assert!(e.contains("rules") && e.contains("rdw-2099"), "{e}");
        assert_eq!(Rules::V2027_3.resolve(None, "2to1"), "2to1");
        assert_eq!(
            Rules::Legacy.resolve(Some(Slot::Reset), "2to1"),
            "2to1-paper"
        );
        assert_eq!(Rules::Legacy.resolve(None, "t2f"), "t2f");
        // A slot's rename leaves the same name in the other slots alone.
        assert_eq!(
            Rules::Legacy.resolve(Some(Slot::Reset), "apf"),
            "apf-openrdw"
        );
        assert_eq!(Rules::Legacy.resolve(Some(Slot::Curvature), "apf"), "apf");
        assert_eq!(Rules::Legacy.resolve(None, "apf"), "apf");
        // And back, for the labels a legacy result was written with.
        assert_eq!(
            Rules::Legacy.as_written(Some(Slot::Reset), "2to1-paper"),
            "2to1"
        );
        assert_eq!(
            Rules::Legacy.as_written(Some(Slot::Reset), "apf-openrdw"),
            "apf"
        );
        assert_eq!(
            Rules::V2027_3.as_written(Some(Slot::Reset), "2to1-paper"),
            "2to1-paper"
        );
        assert_eq!(Rules::Legacy.wilcoxon_exact_max(), 25);
        assert_eq!(Rules::V2027_3.wilcoxon_exact_max(), 50);
        assert_eq!(Rules::Legacy.rank_clusters(), None);
        assert_eq!(Rules::V2027_3.rank_clusters(), Some(5));
        // rdw-2027.4 measures as rdw-2027.3 does, and adds crowd cells.
        let v4 = Rules::of(Some("rdw-2027.4")).unwrap();
        assert_eq!(v4, Rules::V2027_4);
        assert_eq!(v4.rank_metric(), Rules::V2027_3.rank_metric());
        assert_eq!(v4.wilcoxon_exact_max(), 50);
        assert_eq!(v4.rank_clusters(), Some(5));
        assert_eq!(v4.resolve(Some(Slot::Reset), "2to1"), "2to1");
        assert!(v4.v3_metrics() && v4.crowd_cells() && !Rules::V2027_3.crowd_cells());
    }
}

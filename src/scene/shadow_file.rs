//! The `[shadows]` table of scene files (see [`super::ShadowSettings`]).

use serde::de::{self, Deserializer};
use serde::Deserialize;

use super::ranges;
use super::shadows::{ShadowFilter, ShadowSettings};
use super::values::{bounded, Positive};

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct ShadowsFile {
    resolution: Option<Resolution>,
    filter: Option<FilterName>,
    kernel: Option<Kernel>,
    bias: Option<Bias>,
    distance: Option<Positive>,
}

#[derive(Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "kebab-case")]
enum FilterName {
    Hard,
    Pcf,
}

bounded!(
    /// Texels per side of a shadow map.
    Resolution(u32), ranges::SHADOW_RESOLUTION);
bounded!(
    /// The side of a PCF kernel: odd.
    Kernel(u32), ranges::PCF_KERNEL);
bounded!(
    /// The depth bias in texels.
    Bias(f64), ranges::SHADOW_BIAS);

impl ShadowsFile {
    /// The settings, defaults filled in. `filter = "hard"` with a `kernel` other than 1 is an
    /// error the caller reports at the kernel's position (`Err(())`).
    pub(super) fn settings(&self) -> Result<ShadowSettings, &'static str> {
        let d = ShadowSettings::default();
        let kernel = self.kernel.as_ref().map(|k| k.0);
        let filter = match (self.filter, kernel) {
            (Some(FilterName::Hard), Some(k)) if k != 1 => {
                return Err("`kernel` applies to filter = \"pcf\" (a hard filter has 1 tap)")
            }
            (Some(FilterName::Hard), _) => ShadowFilter::Hard,
            (_, Some(k)) => ShadowFilter::with_kernel(k),
            (_, None) => d.filter,
        };
        Ok(ShadowSettings {
            resolution: self.resolution.as_ref().map_or(d.resolution, |r| r.0),
            filter,
            bias: self.bias.as_ref().map_or(d.bias, |b| b.0),
            distance: self.distance.map(|p| p.0),
        })
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use crate::scene::{parse_scene, ShadowFilter, ShadowSettings};

    fn scene(text: &str) -> Result<crate::Scene, String> {
        parse_scene(text, Path::new("s.toml")).map_err(|e| e.to_string())
    }

    const LIGHT: &str = "[[light]]\nkind = \"point\"\nposition = [0, 1, 0]\n";

    #[test]
    fn shadows_are_off_unless_a_light_asks_and_the_table_sets_the_maps() {
        let s = scene(LIGHT).unwrap();
        assert!(!s.lights[0].casts_shadows());
        assert_eq!(s.shadows, ShadowSettings::default());
        let s = scene(&format!(
            "{LIGHT}shadows = true\n[shadows]\nresolution = 512\nfilter = \"pcf\"\nkernel = 5\nbias = 0.5\ndistance = 40\n"
        ))
        .unwrap();
        assert!(s.lights[0].casts_shadows());
        assert_eq!(
            s.shadows,
            ShadowSettings {
                resolution: 512,
                filter: ShadowFilter::Pcf { kernel: 5 },
                bias: 0.5,
                distance: Some(40.0),
            }
        );
        let hard = scene("[shadows]\nfilter = \"hard\"\n").unwrap();
        assert_eq!(hard.shadows.filter, ShadowFilter::Hard);
        assert_eq!(
            scene("[shadows]\nkernel = 1\n").unwrap().shadows.filter,
            ShadowFilter::Hard
        );
        assert_eq!(
            scene("[shadows]\nfilter = \"hard\"\nkernel = 1\n")
                .unwrap()
                .shadows
                .filter,
            ShadowFilter::Hard
        );
    }

    #[test]
    fn bad_shadow_values_name_the_line_the_key_and_the_range() {
        for (text, want) in [
            ("[shadows]\nresolution = 0\n", "s.toml:2:14"),
            (
                "[shadows]\nresolution = 16385\n",
                "must be an integer in 1..=16384",
            ),
            ("[shadows]\nkernel = 4\n", "must be an odd integer in 1..=9"),
            (
                "[shadows]\nkernel = 11\n",
                "must be an odd integer in 1..=9",
            ),
            (
                "[shadows]\nbias = 17\n",
                "must be a number in 0..=16 (texels)",
            ),
            ("[shadows]\nbias = -1\n", "must be a number in 0..=16"),
            ("[shadows]\ndistance = 0\n", "must be a finite number > 0"),
            ("[shadows]\nfilter = \"soft\"\n", "soft"),
            (
                "[shadows]\nfilter = \"hard\"\nkernel = 3\n",
                "`kernel` applies to filter = \"pcf\"",
            ),
            ("[shadows]\nsize = 3\n", "size"),
            (&format!("{LIGHT}shadows = 1\n"), "s.toml:4:11"),
        ] {
            let err = scene(text).unwrap_err();
            assert!(err.contains(want), "{text:?}: {err}");
        }
    }

    #[test]
    fn validate_applies_the_same_ranges_to_settings_made_in_code() {
        let ok = ShadowSettings::default();
        assert!(ok.validate().is_ok());
        for (bad, key) in [
            (
                ShadowSettings {
                    resolution: 0,
                    ..ok
                },
                "shadows.resolution",
            ),
            (
                ShadowSettings {
                    resolution: 16385,
                    ..ok
                },
                "shadows.resolution",
            ),
            (
                ShadowSettings {
                    filter: ShadowFilter::Pcf { kernel: 2 },
                    ..ok
                },
                "shadows.kernel",
            ),
            (
                ShadowSettings {
                    filter: ShadowFilter::Pcf { kernel: 0 },
                    ..ok
                },
                "shadows.kernel",
            ),
            (
                ShadowSettings {
                    filter: ShadowFilter::Pcf { kernel: 11 },
                    ..ok
                },
                "shadows.kernel",
            ),
            (
                ShadowSettings {
                    bias: f64::NAN,
                    ..ok
                },
                "shadows.bias",
            ),
            (ShadowSettings { bias: 16.5, ..ok }, "shadows.bias"),
            (ShadowSettings { bias: -0.1, ..ok }, "shadows.bias"),
            (
                ShadowSettings {
                    distance: Some(0.0),
                    ..ok
                },
                "shadows.distance",
            ),
            (
                ShadowSettings {
                    distance: Some(f64::INFINITY),
                    ..ok
                },
                "shadows.distance",
            ),
        ] {
            let err = bad.validate().unwrap_err().to_string();
            assert!(err.contains(key), "{bad:?}: {err}");
        }
        for fine in [
            ShadowSettings {
                resolution: 1,
                ..ok
            },
            ShadowSettings {
                resolution: 16384,
                ..ok
            },
            ShadowSettings {
                filter: ShadowFilter::Pcf { kernel: 9 },
                ..ok
            },
            ShadowSettings {
                filter: ShadowFilter::Hard,
                bias: 0.0,
                ..ok
            },
            ShadowSettings {
                bias: 16.0,
                distance: Some(1e-3),
                ..ok
            },
        ] {
            assert!(fine.validate().is_ok(), "{fine:?}");
        }
        let mut scene = crate::Scene::demo();
        scene.shadows.resolution = 0;
        assert!(scene
            .validate()
            .unwrap_err()
            .to_string()
            .contains("shadows.resolution"));
    }

    #[test]
    fn the_normal_offset_is_the_filters_reach_plus_half_a_texel_plus_the_bias() {
        let hard = ShadowSettings {
            filter: ShadowFilter::Hard,
            bias: 1.0,
            ..ShadowSettings::default()
        };
        assert_eq!(hard.normal_offset_texels(), 1.5);
        let pcf5 = ShadowSettings {
            filter: ShadowFilter::Pcf { kernel: 5 },
            bias: 0.25,
            ..hard
        };
        assert_eq!(pcf5.normal_offset_texels(), 2.75);
        assert_eq!(ShadowFilter::with_kernel(1), ShadowFilter::Hard);
        assert_eq!(ShadowFilter::with_kernel(7).kernel(), 7);
        assert_eq!(ShadowFilter::Hard.kernel(), 1);
        assert_eq!(
            (ShadowFilter::Hard.name(), ShadowFilter::default().name()),
            ("hard", "pcf")
        );
        assert_eq!(ShadowFilter::default().kernel(), 3);
    }
}

//! How a [`FeatureKey`] is shown: its kind, then each feature it keeps (`shade shader`, logs).

use std::fmt;

use super::{FeatureKey, PipelineKind, TargetWrite};
use crate::scene::SpecularForm;

impl fmt::Display for FeatureKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.kind {
            PipelineKind::Mode(m) => m.name(),
            PipelineKind::Custom => "custom",
            PipelineKind::Fullscreen => "fullscreen",
            PipelineKind::Floor { faceted: false } => "floor",
            PipelineKind::Floor { faceted: true } => "floor faceted",
        };
        if self.general {
            write!(f, "{kind} general (every feature)")?;
            if self.screen {
                write!(f, " interpolation=screen")?;
            }
            return Ok(());
        }
        let spec = self.specular.map_or("none", SpecularForm::name);
        let maps: Vec<&str> = [
            (self.map_ka, "ka"),
            (self.map_kd, "kd"),
            (self.map_ks, "ks"),
            (self.map_ke, "ke"),
            (self.normal_map, "normal"),
        ]
        .iter()
        .filter_map(|&(on, name)| on.then_some(name))
        .collect();
        write!(
            f,
            "{kind} specular={spec} directional={} point={} spot={}{} attenuation={} spot_smooth={} ambient={} two_sided={} cull_back={} geometric_normal={} vertex_color={} tone_map={}{}",
            self.directional, self.point, self.spot,
            if self.lights_overflow { " lights_overflow" } else { "" },
            self.attenuation, self.spot_smooth, self.ambient, self.two_sided, self.cull_back, self.geometric_normal, self.vertex_color, self.tone.name(),
            match self.target {
                TargetWrite::Value => "",
                TargetWrite::HalfClamped => " target=half",
                TargetWrite::F32Bits => " target=f32-bits",
            }
        )?;
        if !maps.is_empty() {
            write!(f, " maps={}", maps.join(","))?;
        }
        if self.emissive {
            write!(f, " emissive")?;
        }
        if self.alpha_mask {
            write!(f, " alpha_mask")?;
        }
        if self.alpha_blend {
            write!(f, " alpha_blend")?;
        }
        if self.shadows {
            write!(f, " shadows=kernel{}", self.shadow_kernel)?;
        }
        if self.screen {
            write!(f, " interpolation=screen")?;
        }
        if !self.diffuse {
            write!(f, " diffuse=none")?;
        }
        if self.term_visibility {
            write!(f, " term=visibility")?;
        }
        Ok(())
    }
}

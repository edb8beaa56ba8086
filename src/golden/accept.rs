//! Taking an earlier run's actual image as a reference: [`Checker::accept`].

use std::path::PathBuf;

use image::RgbaImage;

use super::checker::{validate_name, Checker};
use super::error::GoldenError;
use super::references::Provenance;

impl Checker {
    /// Takes `image` (the actual image of an earlier run, rendered by this checker's adapter and
    /// backend) as `name`'s reference, written where [`bless_path`](Self::bless_path) says, with
    /// its sidecar; returns the file written. This is what `shade check --accept` does.
    ///
    /// # Errors
    ///
    /// [`GoldenError::OtherAdapter`] when that file exists and its sidecar names another
    /// adapter, or it has none (unless `force`); I/O errors.
    pub fn accept(
        &self,
        name: &str,
        image: &RgbaImage,
        force: bool,
    ) -> Result<PathBuf, GoldenError> {
        let target = self.accept_target(name, force)?;
        self.write_reference(&target, image, "accept")?;
        Ok(target)
    }

    /// Where [`accept`](Self::accept) would write `name`'s reference, after its checks; writes
    /// nothing (to vet a whole run before accepting any of it).
    ///
    /// # Errors
    ///
    /// As [`accept`](Self::accept).
    pub fn accept_target(&self, name: &str, force: bool) -> Result<PathBuf, GoldenError> {
        validate_name(name)?;
        let target = self.bless_path(name)?;
        if target.is_file() && !force {
            let ours = self.adapter_info.as_deref();
            let refused = |theirs: String| GoldenError::OtherAdapter {
                reference: target.clone(),
                theirs,
                ours: ours.unwrap_or("an unknown adapter").to_owned(),
            };
            match Provenance::read(&target)? {
                None => return Err(refused("an unknown adapter (no sidecar)".to_owned())),
                Some(p) if p.adapter.as_deref() != ours => {
                    return Err(refused(
                        p.adapter.unwrap_or_else(|| "an unknown adapter".to_owned()),
                    ))
                }
                Some(_) => {}
            }
        }
        Ok(target)
    }
}

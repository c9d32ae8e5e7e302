//! Where a result came from, as every report states it: this program's
//! version and the git commit it was built from, and the ODE it ran on
//! (libode's version as pkg-config gave it to the build, and ODE's own
//! configuration string, such as its precision).

use serde::Serialize;

/// The provenance of a set of results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Provenance {
    /// The `tacit-reach` crate's version.
    pub crate_version: &'static str,
    /// The commit built from (12 hex digits, `-dirty` when tracked files
    /// differed from it), or `unknown` outside a git checkout.
    pub commit: &'static str,
    /// libode's version, as pkg-config reported it when building.
    pub libode_version: &'static str,
    /// ODE's configuration string (`dGetConfiguration`).
    pub ode_configuration: String,
}

impl Provenance {
    /// The provenance of this build on this ODE.
    ///
    /// # Errors
    ///
    /// [`ode::OdeError`] when ODE's configuration cannot be read.
    pub fn current() -> Result<Provenance, ode::OdeError> {
        Ok(Provenance {
            crate_version: env!("CARGO_PKG_VERSION"),
            commit: env!("REACH_GIT_COMMIT"),
            libode_version: env!("REACH_LIBODE_VERSION"),
            ode_configuration: ode::configuration()?,
        })
    }

    /// The line a markdown report ends with.
    pub fn markdown_line(&self) -> String {
        format!(
            "\n---\n\nMade by reach {} (commit {}) on libode {} (ODE configuration: `{}`).\n",
            self.crate_version,
            self.commit,
            self.libode_version,
            self.ode_configuration.trim()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_build_states_its_commit_and_libode() {
        let p = Provenance::current().unwrap();
        assert_eq!(p.libode_version, env!("REACH_LIBODE_VERSION"));
        assert!(p.libode_version.starts_with("0.16"), "{}", p.libode_version);
        // Built from a git checkout: its commit; else `unknown`.
        if std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(".git")
            .exists()
        {
            let hex = p.commit.trim_end_matches("-dirty");
            assert_eq!(hex.len(), 12, "{}", p.commit);
            assert!(hex.chars().all(|c| c.is_ascii_hexdigit()), "{}", p.commit);
        } else {
            assert_eq!(p.commit, "unknown");
        }
        let line = p.markdown_line();
        assert!(
            line.contains(p.commit) && line.contains("libode 0.16"),
            "{line}"
        );
    }
}

//! The up-front cost check of every command: [`mca_tuning::cost`]'s estimate, admitted or refused
//! by [`Estimate::admit`], printed on stderr.

pub use mca_tuning::cost::*;

/// A command's up-front check of an [`Estimate`]: printed (stderr) and refused above the limits
/// unless `--allow-expensive`.
pub trait Check {
    /// Print the estimate and refuse it above the limits unless `allow`.
    fn check(&self, allow: bool) -> Result<(), mca_tuning::TuningError>;
}

impl Check for Estimate {
    fn check(&self, allow: bool) -> Result<(), mca_tuning::TuningError> {
        match self.admit(allow) {
            Ok(admitted) => {
                eprintln!("{}", admitted.line);
                if admitted.over {
                    eprintln!("--allow-expensive: running it anyway");
                }
                Ok(())
            }
            // The estimate's line comes before the refusal.
            Err(e @ mca_tuning::TuningError::TooExpensive { .. }) => {
                eprintln!("{}", self.line());
                Err(e)
            }
            Err(e) => Err(e),
        }
    }
}

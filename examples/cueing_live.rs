//! The streaming API as a live simulator loop would use it: one vehicle sample in, one platform
//! command out, every 10 ms. The controller allocates nothing per step; a corrupted (NaN)
//! sample is rejected with an error and leaves the controller state untouched, so the loop can
//! simply skip it.
//!
//! `cargo run --release --example cueing_live`

use mca::cueing::{Channel, Recording};
use mca::cueing::{ChannelSample, CueingAlgorithm, CueingConfig, MpcCueing};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cfg = CueingConfig::default().validate()?; // (Np, Nc) = (570, 18), decay-next reference
    let mut mca = MpcCueing::new(&cfg)?;
    // Stand-in for the driving simulator: the built-in drive, sample by sample.
    let drive = Recording::builtin(cfg.dt())?.channel(Channel::Longitudinal)?;
    let mut worst_us = 0.0f64;
    let mut infeasible = 0usize;
    for (k, sample) in drive.samples().enumerate() {
        // Every 700th sample arrives corrupted; the controller must reject it and carry on.
        let incoming = if k % 700 == 350 {
            ChannelSample {
                a: f64::NAN,
                ..sample
            }
        } else {
            sample
        };
        let t0 = std::time::Instant::now();
        match mca.step(&incoming) {
            Ok(cmd) => {
                worst_us = worst_us.max(t0.elapsed().as_secs_f64() * 1e6);
                infeasible += usize::from(mca.diagnostics().infeasible);
                if k % 500 == 0 {
                    println!(
                        "t = {:5.2} s  vehicle a_x = {:6.2} m/s²  ->  platform a_x = {:7.4} m/s², ω = {:7.4} rad/s",
                        sample.t, sample.a, cmd.a_x, cmd.w_pitch
                    );
                }
            }
            Err(e) => {
                println!("t = {:5.2} s  rejected sample: {e}", sample.t);
                // The sample is dropped; resend the clean one so the stream stays in step.
                mca.step(&sample)?;
            }
        }
    }
    println!(
        "{} samples, {} infeasible-step fallbacks, slowest step {:.1} µs",
        drive.len(),
        infeasible,
        worst_us
    );
    Ok(())
}

//! Drawing an episode for a person: the planar Cassie as a stick figure from MuJoCo's body
//! positions, as a filmstrip of frames (SVG).

use std::path::Path;

use plotters::prelude::*;
use rl_core::{GaussianMlpPolicy, Result, RlError};

use crate::evaluation::Perturbation;
use crate::experiment::CassieOptions;

/// What drives the robot in a rendered episode.
pub enum Driver<'a> {
    /// A policy's mean action.
    Policy(&'a GaussianMlpPolicy),
    /// The scripted task-space standing controller (`CassieStand::standing_action`).
    Scripted,
}

/// One drawn frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Control step.
    pub step: usize,
    /// Pelvis height (m).
    pub height: f64,
    /// The stick figure (see `CassieStand::skeleton`).
    pub segments: Vec<[[f64; 2]; 2]>,
}

/// Runs one episode of cassie-stand (reset seeded `seed`) and keeps a frame every `every`
/// control steps (and the last one).
///
/// # Errors
/// If the env cannot be built, the policy does not fit it, or `every` is zero.
#[cfg(feature = "mujoco")]
pub fn cassie_episode(
    cassie: &CassieOptions,
    driver: &Driver<'_>,
    perturbation: &Perturbation,
    seed: u64,
    every: usize,
) -> Result<Vec<Frame>> {
    use burn::module::Module;
    use rl_core::{Env, Policy};
    if every == 0 {
        return Err(RlError::InvalidConfig(
            "the frame interval must be positive".into(),
        ));
    }
    let mut env = crate::evaluation::perturbed_cassie(cassie, perturbation)?;
    let policy = match driver {
        Driver::Policy(p) => {
            crate::evaluation::ensure_policy_fits(&env, p)?;
            Some(p.valid())
        }
        Driver::Scripted => None,
    };
    let mut observation = env.reset(Some(seed));
    let frame = |env: &rl_envs::cassie::CassieStand, step| Frame {
        step,
        height: env.pelvis_height(),
        segments: env.skeleton(),
    };
    let mut frames = vec![frame(&env, 0)];
    for step in 1..=env.max_episode_steps() {
        let action = match &policy {
            Some(p) => p.deterministic_action(&observation),
            None => env.standing_action()?,
        };
        let result = env.step(&action)?;
        observation = result.observation;
        let done = result.terminated || result.truncated;
        if step % every == 0 || done {
            frames.push(frame(&env, step));
        }
        if done {
            break;
        }
    }
    Ok(frames)
}

/// Draws `frames` side by side (each shifted 0.9 m further right), with the floor and each
/// frame's time and pelvis height, into an SVG file.
///
/// # Errors
/// If there are no frames or the file cannot be written.
pub fn draw_filmstrip(frames: &[Frame], title: &str, path: &Path) -> Result<()> {
    let draw = || -> std::result::Result<(), Box<dyn std::error::Error>> {
        if frames.is_empty() {
            return Err("no frames to draw".into());
        }
        let spacing = 0.9;
        let width = spacing * frames.len() as f64;
        let root =
            SVGBackend::new(path, ((260 * frames.len()).max(400) as u32, 420)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .build_cartesian_2d(-0.45..(width - 0.45), -0.15..1.3)?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(-0.45, 0.0), (width - 0.45, 0.0)],
            BLACK.stroke_width(2),
        )))?;
        for (i, f) in frames.iter().enumerate() {
            // Centre each frame on its pelvis's horizontal position.
            let centre = f.segments.first().map_or(0.0, |s| s[0][0]);
            let shift = i as f64 * spacing - centre;
            let color = if f.height < rl_envs::cassie::FALL_HEIGHT {
                RED
            } else {
                BLUE
            };
            chart.draw_series(f.segments.iter().map(|s| {
                PathElement::new(
                    vec![(s[0][0] + shift, s[0][1]), (s[1][0] + shift, s[1][1])],
                    color.stroke_width(3),
                )
            }))?;
            chart.draw_series(std::iter::once(Text::new(
                format!("t {:.2} s, h {:.3} m", f.step as f64 * 0.005, f.height),
                (i as f64 * spacing - 0.4, -0.08),
                ("sans-serif", 13),
            )))?;
        }
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| RlError::Io {
        path: path.display().to_string(),
        source: std::io::Error::other(e.to_string()),
    })
}

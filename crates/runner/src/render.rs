//! Episodes as frames for a person to look at: what an env's [`Renderer`] draws (stick-figure
//! segments in metres), recorded here; turning frames into pictures is the CLI's.

use rl_core::{Env, GaussianMlpPolicy, Policy, Result};

/// What drives the env in a rendered episode.
#[derive(Clone, Copy)]
pub enum Driver<'a> {
    /// A policy's mean action.
    Policy(&'a GaussianMlpPolicy),
    /// The env's scripted controller ([`Renderer::scripted_action`]).
    Scripted,
}

/// One drawn frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Control step.
    pub step: usize,
    /// The height the env reports (Cassie: the pelvis; the pendulum: the rod tip), m.
    pub height: f64,
    /// The stick figure: segments `[from, to]` in metres; the first one's start is the
    /// frame's centre (pelvis, pivot).
    pub segments: Vec<[[f64; 2]; 2]>,
    /// Whether the robot has fallen (drawn red).
    pub fallen: bool,
    /// The caption under the frame.
    pub label: String,
}

/// How an env's films look.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilmStyle {
    /// Seconds between two control steps.
    pub step_seconds: f64,
    /// Draw a floor at height 0.
    pub floor: bool,
    /// How far from its first segment's start any frame can reach, when known (the
    /// pendulum's rod): the drawing then shows that whole circle.
    pub reach: Option<f64>,
    /// Draw every this many steps in an animation.
    pub animation_every: usize,
    /// What [`Frame::height`] is, for titles.
    pub height_name: &'static str,
    /// The name of the picture `train` draws of the final policy (`stance`).
    pub after_training: &'static str,
}

/// An episode as frames.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    /// The frames, in order.
    pub frames: Vec<Frame>,
    /// How it looks.
    pub style: FilmStyle,
}

impl Film {
    /// Every frame whose step is a multiple of `every`, and the last.
    pub fn every(&self, every: usize) -> Film {
        let last = self.frames.last().map(|f| f.step);
        Film {
            frames: self
                .frames
                .iter()
                .filter(|f| f.step % every.max(1) == 0 || Some(f.step) == last)
                .cloned()
                .collect(),
            ..self.clone()
        }
    }
}

/// How to draw an env's episodes (an optional part of a [`crate::catalog::CatalogEnv`]).
pub trait Renderer<E>: Send + Sync {
    /// The frame of the env as it is now, after `step` control steps.
    fn frame(&self, env: &E, step: usize) -> Frame;

    /// How its films look.
    fn style(&self) -> FilmStyle;

    /// The action of the env's scripted controller, if it has one.
    fn scripted_action(&self, env: &mut E) -> Option<Result<Vec<f32>>> {
        let _ = env;
        None
    }
}

/// One episode of `env` from a reset seeded `seed`, driven by `driver`: the frame of the
/// reset, of every `every`-th step and of the last.
///
/// # Errors
/// If `every` is zero, the policy does not fit the env, the env has no scripted controller,
/// or a step fails.
pub(crate) fn record<E: Env>(
    env: &mut E,
    renderer: &dyn Renderer<E>,
    driver: Driver<'_>,
    seed: u64,
    every: usize,
) -> Result<Film> {
    rl_core::error::require(every > 0, "the frame interval must be positive")?;
    let actor = match driver {
        Driver::Policy(p) => {
            crate::evaluation::ensure_policy_fits(env, p)?;
            Some(p.actor())
        }
        Driver::Scripted => None,
    };
    let mut observation = env.reset(Some(seed));
    let mut frames = vec![renderer.frame(env, 0)];
    for step in 1..=env.max_episode_steps() {
        let action = match &actor {
            Some(a) => rl_core::Actor::deterministic_action(a, &observation),
            None => renderer.scripted_action(env).unwrap_or_else(|| {
                Err(rl_core::RlError::InvalidConfig(
                    "this env has no scripted controller: give a policy (--checkpoint)".into(),
                ))
            })?,
        };
        let result = env.step(&action)?;
        observation = result.observation;
        let done = result.terminated || result.truncated;
        if step % every == 0 || done {
            frames.push(renderer.frame(env, step));
        }
        if done {
            break;
        }
    }
    Ok(Film {
        frames,
        style: renderer.style(),
    })
}

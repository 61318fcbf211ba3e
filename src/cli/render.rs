//! `render`: one episode of a saved policy (or of the env's scripted controller) drawn as a
//! filmstrip and an animation; and the picture `train` draws of its final policy.

use std::path::{Path, PathBuf};

use rl_runner::EnvCatalog;
use rl_runner::checkpoint::describe_options;
use rl_runner::evaluation::Perturbation;
use rl_runner::render::{Driver, Film};
use rl_runner::run_dir::{RunDirectory, ensure_writable};
use rl_runner::spec::EnvChoice;

use super::args::{EnvArgs, PerturbationArgs, load_policy};
use super::draw::{draw_filmstrip, write_animation};
use super::output::say;

/// The `render` command's flags.
pub struct RenderRequest<'a> {
    /// The policy, or `None` for the env's scripted controller.
    pub checkpoint: Option<&'a Path>,
    /// The env flags.
    pub env: &'a EnvArgs,
    /// The reset's seed.
    pub seed: u64,
    /// A filmstrip frame every this many steps.
    pub every: usize,
    /// The filmstrip to write.
    pub out: &'a Path,
    /// Harder starts.
    pub perturbation: &'a PerturbationArgs,
}

/// `render`.
///
/// # Errors
/// An unreadable policy; an env without a renderer (or scripted controller); a file that
/// cannot be written.
pub fn render(catalog: &EnvCatalog, request: &RenderRequest<'_>) -> rl_core::Result<()> {
    ensure_writable(request.out)?;
    let loaded = request
        .checkpoint
        .map(|path| load_policy(catalog, path))
        .transpose()?;
    let trained_on = loaded.as_ref().and_then(|(_, t)| t.as_ref());
    if loaded.is_none() && request.env.env.is_none() {
        return Err(rl_core::RlError::InvalidConfig(
            "render needs --checkpoint (a policy), or --env for that env's scripted controller"
                .into(),
        ));
    }
    let env = request.env.over(catalog, trained_on)?;
    let driver = loaded
        .as_ref()
        .map_or(Driver::Scripted, |(p, _)| Driver::Policy(p));
    let who = match request.checkpoint {
        Some(file) => format!(
            "policy {}",
            file.file_name().map_or(file, Path::new).display()
        ),
        None => "scripted controller".to_string(),
    };
    let film = catalog.get(&env.name)?.film(
        &env.options,
        driver,
        &request.perturbation.get(),
        request.seed,
        1,
    )?;
    let (title, animation) = draw(&film, &env, &who, request.every, request.out)?;
    say!(
        "{title}\nfilmstrip written to {} (and .png), animation to {}",
        request.out.display(),
        animation.display()
    );
    Ok(())
}

/// Draws `film` as a filmstrip at `out` (every `every` steps) and an animation beside it;
/// returns the title and the animation's path.
fn draw(
    film: &Film,
    env: &EnvChoice,
    who: &str,
    every: usize,
    out: &Path,
) -> rl_core::Result<(String, PathBuf)> {
    rl_core::error::require(every > 0, "--every must be positive")?;
    let last = film.frames.last().expect("at least the first frame");
    let options = describe_options(&env.options);
    let title = format!(
        "{}{}, {who}: {} steps, final {} {:.3} m",
        env.name,
        if options.is_empty() {
            String::new()
        } else {
            format!(" ({options})")
        },
        last.step,
        film.style.height_name,
        last.height
    );
    // A filmstrip of at most this many frames (wider ones are unreadable and huge).
    const MAX_FRAMES: usize = 40;
    let frames = film.frames.len().div_ceil(every);
    if frames > MAX_FRAMES {
        return Err(rl_core::RlError::InvalidConfig(format!(
            "--every {every} would draw {frames} frames of this {}-step episode: give --every {} or more",
            last.step,
            last.step.div_ceil(MAX_FRAMES - 1).max(1)
        )));
    }
    draw_filmstrip(&film.every(every), &title, out)?;
    let animation = out.with_extension("anim.svg");
    write_animation(&film.every(film.style.animation_every), &title, &animation)?;
    Ok((title, animation))
}

/// The picture `train` draws of its final policy (`policy`) in `dir`: one episode from seed
/// 0, a frame every 100 steps, named by the env's renderer (`stance.svg`).
///
/// # Errors
/// As [`render`].
pub fn draw_episode(
    catalog: &EnvCatalog,
    policy: &Path,
    env: &EnvChoice,
    dir: &RunDirectory,
) -> rl_core::Result<PathBuf> {
    let (policy_net, _) = load_policy(catalog, policy)?;
    let film = catalog.get(&env.name)?.film(
        &env.options,
        Driver::Policy(&policy_net),
        &Perturbation::default(),
        0,
        1,
    )?;
    let out = dir.file(&format!("{}.svg", film.style.after_training));
    let every = 100.max(film.frames.len().div_ceil(39));
    draw(&film, env, "policy policy.json", every, &out)?;
    Ok(out)
}

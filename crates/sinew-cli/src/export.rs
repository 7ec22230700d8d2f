//! `sinew export mjcf HAND [-o FILE]`: writes an MJCF model of the hand for MuJoCo (bodies,
//! joints, inertials, mimic equalities, one fixed tendon and one pull-only actuator per sinew
//! tendon; `sinew_mjcf`, `docs/mujoco.md`). The MJCF goes to stdout, or to FILE with a
//! summary on stdout (JSON with `--json`); notes on what was left out go to stderr.

use std::path::PathBuf;

use anyhow::Context as _;
use serde_json::json;
use sinew::mjcf::{
    ActuatorKind, DEFAULT_TENDON_DAMPING, DEFAULT_TENDON_STIFFNESS, DEFAULT_TIMESTEP, ExportError,
    ExportOptions, Integrator, MissingCollision, PassiveJoints, Solref,
};

use crate::{Context, Subcommand, Units, load_hand};

/// Arguments of `sinew export`.
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// The format.
    #[command(subcommand)]
    pub format: ExportFormat,
}

/// The formats `sinew export` writes.
#[derive(Debug, clap::Subcommand)]
pub enum ExportFormat {
    /// MJCF for MuJoCo: bodies, joints, inertials, mimic equalities, fixed tendons with
    /// τ = R f and one pull-only actuator per tendon.
    Mjcf(MjcfArgs),
}

/// How the tendons are driven (`--actuator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ActuatorArg {
    /// ctrl is the tension (N), within [0, f_max].
    Ideal,
    /// ctrl is the drive position (m); tension = clamp(k (x − e) − c ė, 0, f_max).
    Elastic,
}

/// MuJoCo's integrator (`--integrator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum IntegratorArg {
    /// Semi-implicit Euler.
    Euler,
    /// Implicit in joint and actuator damping.
    Implicitfast,
    /// Fully implicit in the velocity-dependent forces.
    Implicit,
    /// Fourth-order Runge–Kutta.
    Rk4,
}

/// Collision geometry of links without `<collision>` (`--collision`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CollisionArg {
    /// Copied from the link's visual primitives.
    FromVisual,
    /// None.
    None,
}

/// Passive joints, driven by no finger (`--passive-joints`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PassiveArg {
    /// Fixed at 0 (or the nearer limit), as the simulator locks them.
    Lock,
    /// Free MuJoCo joints.
    Keep,
}

/// Arguments of `sinew export mjcf`.
#[derive(Debug, clap::Args)]
pub struct MjcfArgs {
    /// The hand file (URDF with sinew tendon annotations).
    pub hand: String,
    /// Write the MJCF here instead of stdout (and print a summary).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// How the tendons are driven.
    #[arg(long, value_enum, default_value_t = ActuatorArg::Ideal)]
    pub actuator: ActuatorArg,
    /// Physics step, s.
    #[arg(long, default_value_t = DEFAULT_TIMESTEP, allow_hyphen_values = true)]
    pub timestep: f64,
    /// MuJoCo's integrator.
    #[arg(long, value_enum, default_value_t = IntegratorArg::Implicitfast)]
    pub integrator: IntegratorArg,
    /// Gravity in the hand's root frame, m/s², as X,Y,Z.
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        num_args = 1,
        default_value = "0,0,-9.80665"
    )]
    pub gravity: Vec<f64>,
    /// Collision geometry of links without <collision>.
    #[arg(long, value_enum, default_value_t = CollisionArg::FromVisual)]
    pub collision: CollisionArg,
    /// Leave the visual geoms out.
    #[arg(long)]
    pub no_visuals: bool,
    /// Passive joints (movable, driven by no finger).
    #[arg(long, value_enum, default_value_t = PassiveArg::Lock)]
    pub passive_joints: PassiveArg,
    /// `solref` of the mimic equalities and joint limits: stiff (a time constant of two
    /// steps), mujoco (MuJoCo's default) or TIME,RATIO.
    #[arg(long, default_value = "stiff", value_parser = parse_solref)]
    pub solref: Solref,
    /// With --actuator elastic: stiffness of tendons without a `stiffness` attribute, N/m
    /// [default: 20000, the simulator's].
    #[arg(long, allow_hyphen_values = true)]
    pub tendon_stiffness: Option<f64>,
    /// With --actuator elastic: damping of tendons without a `damping` attribute, N·s/m
    /// [default: 5, the simulator's].
    #[arg(long, allow_hyphen_values = true)]
    pub tendon_damping: Option<f64>,
}

impl MjcfArgs {
    /// The library options these arguments ask for (not yet validated).
    pub fn options(&self) -> anyhow::Result<ExportOptions> {
        let mut o = ExportOptions::default();
        o.actuator = match self.actuator {
            ActuatorArg::Ideal => {
                if self.tendon_stiffness.is_some() || self.tendon_damping.is_some() {
                    anyhow::bail!(
                        "--tendon-stiffness and --tendon-damping apply to --actuator elastic only"
                    );
                }
                ActuatorKind::Ideal
            }
            ActuatorArg::Elastic => ActuatorKind::Elastic {
                default_stiffness: self.tendon_stiffness.unwrap_or(DEFAULT_TENDON_STIFFNESS),
                default_damping: self.tendon_damping.unwrap_or(DEFAULT_TENDON_DAMPING),
            },
        };
        o.timestep = self.timestep;
        o.integrator = match self.integrator {
            IntegratorArg::Euler => Integrator::Euler,
            IntegratorArg::Implicitfast => Integrator::ImplicitFast,
            IntegratorArg::Implicit => Integrator::Implicit,
            IntegratorArg::Rk4 => Integrator::Rk4,
        };
        let [gx, gy, gz] = self.gravity[..] else {
            anyhow::bail!(
                "--gravity takes three comma-separated numbers X,Y,Z in m/s², got {}",
                self.gravity.len()
            );
        };
        o.gravity = [gx, gy, gz];
        o.missing_collision = match self.collision {
            CollisionArg::FromVisual => MissingCollision::FromVisual,
            CollisionArg::None => MissingCollision::None,
        };
        o.visuals = !self.no_visuals;
        o.solref = self.solref;
        o.passive_joints = match self.passive_joints {
            PassiveArg::Lock => PassiveJoints::Lock,
            PassiveArg::Keep => PassiveJoints::Keep,
        };
        Ok(o)
    }
}

fn parse_solref(s: &str) -> Result<Solref, String> {
    s.parse().map_err(|_| {
        "expected stiff, mujoco, or a time constant and a damping ratio as TIME,RATIO".to_owned()
    })
}

/// The command-line flag of a library option.
fn flag(option: &str) -> String {
    format!("--{}", option.replace('_', "-"))
}

impl Subcommand for ExportArgs {
    fn run(&self, ctx: &mut Context<'_>) -> anyhow::Result<()> {
        match &self.format {
            ExportFormat::Mjcf(args) => args.run(ctx),
        }
    }
}

impl Subcommand for MjcfArgs {
    fn run(&self, ctx: &mut Context<'_>) -> anyhow::Result<()> {
        if ctx.units != Units::Si {
            anyhow::bail!(
                "--units {} does not apply to `sinew export`: the MJCF file and its options are SI \
                 (m, kg, N, s)",
                ctx.units.name()
            );
        }
        if ctx.json && self.output.is_none() {
            anyhow::bail!(
                "--json prints a summary of the export, which needs -o FILE for the MJCF itself"
            );
        }
        let options = self.options()?;
        if let Err(ExportError::BadOption {
            option,
            value,
            expected,
        }) = options.validate()
        {
            // Named by its flag; `tendon_*` only matter with --actuator elastic.
            anyhow::bail!("{} {value} is invalid: expected {expected}", flag(option));
        }
        let hand = load_hand(&self.hand)?;
        let export = sinew::mjcf::export_with_report(&hand, &options)
            .with_context(|| format!("cannot export `{}` as MJCF", self.hand))?;
        let r = &export.report;
        for note in &r.notes {
            writeln!(ctx.err, "note: {note}")?;
        }
        let Some(path) = &self.output else {
            ctx.out.write_all(export.xml.as_bytes())?;
            return Ok(());
        };
        std::fs::write(path, &export.xml)
            .with_context(|| format!("cannot write the MJCF file `{}` (-o)", path.display()))?;
        if ctx.json {
            let v = json!({
                "hand": hand.name(),
                "file": path.display().to_string(),
                "actuator": options.actuator.name(),
                "bodies": r.bodies,
                "joints": r.joints,
                "locked_joints": r.locked_joints.iter().map(|(j, v)| json!({"joint": j, "value": v})).collect::<Vec<_>>(),
                "equalities": r.equalities,
                "tendons": r.tendons,
                "spatial_tendons": r.spatial_tendons,
                "sites": r.sites,
                "actuators": r.actuators,
                "visual_geoms": r.visual_geoms,
                "collision_geoms": r.collision_geoms,
                "notes": r.notes,
            });
            writeln!(ctx.out, "{}", serde_json::to_string_pretty(&v)?)?;
        } else {
            let n = |k: usize, one: &str, many: &str| {
                format!("{k} {}", if k == 1 { one } else { many })
            };
            // Tendons through guide sites are spatial; said only where there are any.
            let spatial = if r.spatial_tendons > 0 {
                format!(
                    " ({} through {})",
                    n(r.spatial_tendons, "spatial", "spatial"),
                    n(r.sites, "site", "sites")
                )
            } else {
                String::new()
            };
            writeln!(
                ctx.out,
                "wrote {}: hand `{}`, {}, {} ({} locked), {}, {}{spatial} with {} {} actuators, {} and {}",
                path.display(),
                hand.name(),
                n(r.bodies, "body", "bodies"),
                n(r.joints, "joint", "joints"),
                r.locked_joints.len(),
                n(r.equalities, "mimic equality", "mimic equalities"),
                n(r.tendons, "tendon", "tendons"),
                r.actuators,
                options.actuator.name(),
                n(r.visual_geoms, "visual geom", "visual geoms"),
                n(r.collision_geoms, "collision geom", "collision geoms"),
            )?;
        }
        Ok(())
    }
}

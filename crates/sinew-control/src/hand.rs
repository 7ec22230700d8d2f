//! A hand: one [`FingerController`] per finger, ticked together. (The controller of every
//! finger of a hand file, `for_hand`, is where hand files and controllers meet:
//! `sinew_scenario::ForHand`.)

use alloc::boxed::Box;
use alloc::string::String;
use alloc::vec;
use alloc::vec::Vec;

use sinew_core::{MAX_TENDONS, TendonMap};

use crate::{Command, ControlError, ControllerConfig, FingerController, Measurement, Setpoint};

/// One controller per finger of a hand; fingers may differ in joint count and law.
///
/// [`tick`](Self::tick) ticks every finger and writes their commands into storage allocated
/// at construction (the fingers' own [`FingerController::last_command`] is not used): it
/// never allocates and never panics. Fingers are addressed by index (the
/// order given at construction) or by name.
///
/// It also holds each finger's tension-gauge offsets (what a gauge reads at zero tension,
/// N; zero unless set), which the loops that read sensors subtract with
/// [`correct_tensions`](Self::correct_tensions) before ticking; [`tick`](Self::tick) itself
/// takes the tensions as given.
#[derive(Debug, Clone)]
pub struct HandController {
    names: Vec<String>,
    fingers: Vec<FingerController>,
    commands: Vec<Command>,
    gauge_offsets: Vec<[f64; MAX_TENDONS]>,
}

impl HandController {
    /// A hand from named finger controllers, in order.
    ///
    /// # Errors
    /// [`ControlError::DuplicateFinger`] if two fingers share a name.
    pub fn new(fingers: Vec<(String, FingerController)>) -> Result<Self, ControlError> {
        let mut names = Vec::with_capacity(fingers.len());
        let mut ctrls = Vec::with_capacity(fingers.len());
        for (name, ctrl) in fingers {
            if names.contains(&name) {
                return Err(ControlError::DuplicateFinger { name });
            }
            names.push(name);
            ctrls.push(ctrl);
        }
        let commands = ctrls.iter().map(|c| Command::zeroed(c.joints())).collect();
        Ok(Self {
            names,
            gauge_offsets: vec![[0.0; MAX_TENDONS]; ctrls.len()],
            fingers: ctrls,
            commands,
        })
    }

    /// A hand from (name, tendon map, configuration) triples, in order.
    ///
    /// # Errors
    /// The first failing finger's error as [`ControlError::Finger`] (naming it), or
    /// [`ControlError::DuplicateFinger`].
    pub fn from_configs<'a, S: Into<String>>(
        fingers: impl IntoIterator<Item = (S, &'a TendonMap, &'a ControllerConfig)>,
    ) -> Result<Self, ControlError> {
        let built = fingers
            .into_iter()
            .map(|(name, map, config)| {
                let name: String = name.into();
                match FingerController::new(map, config) {
                    Ok(c) => Ok((name, c)),
                    Err(e) => Err(ControlError::Finger {
                        finger: name,
                        source: Box::new(e),
                    }),
                }
            })
            .collect::<Result<Vec<_>, ControlError>>()?;
        Self::new(built)
    }

    /// Number of fingers.
    pub fn len(&self) -> usize {
        self.fingers.len()
    }

    /// Whether the hand has no fingers.
    pub fn is_empty(&self) -> bool {
        self.fingers.is_empty()
    }

    /// Finger names, in order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.names.iter().map(String::as_str)
    }

    /// Index of the finger called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The controller of finger `index`.
    pub fn finger(&self, index: usize) -> Option<&FingerController> {
        self.fingers.get(index)
    }

    /// The controller of finger `index`, to change gains or setpoints between ticks.
    pub fn finger_mut(&mut self, index: usize) -> Option<&mut FingerController> {
        self.fingers.get_mut(index)
    }

    /// The controller of the finger called `name`.
    pub fn finger_named(&self, name: &str) -> Option<&FingerController> {
        self.index_of(name).map(|i| &self.fingers[i])
    }

    /// The controller of the finger called `name`, mutable.
    pub fn finger_named_mut(&mut self, name: &str) -> Option<&mut FingerController> {
        self.index_of(name).map(move |i| &mut self.fingers[i])
    }

    /// Zeroed measurements, one per finger with its joint count: a buffer to fill each tick.
    pub fn measurement_buffer(&self) -> Vec<Measurement> {
        self.fingers
            .iter()
            .map(|f| Measurement::zeroed(f.joints()))
            .collect()
    }

    /// Zeroed setpoints, one per finger with its joint count.
    pub fn setpoint_buffer(&self) -> Vec<Setpoint> {
        self.fingers
            .iter()
            .map(|f| Setpoint::zeroed(f.joints()))
            .collect()
    }

    /// Ticks every finger: finger i reads `measurements[i]` and `setpoints[i]`. A finger
    /// without an entry (slices too short) gets a [`crate::Fault::WrongSize`] and holds.
    /// Returns the commands, one per finger.
    pub fn tick(&mut self, measurements: &[Measurement], setpoints: &[Setpoint]) -> &[Command] {
        const MISSING_M: Measurement = Measurement::zeroed(0);
        const MISSING_S: Setpoint = Setpoint::zeroed(0);
        for (i, (finger, out)) in self.fingers.iter_mut().zip(&mut self.commands).enumerate() {
            let m = measurements.get(i).unwrap_or(&MISSING_M);
            let s = setpoints.get(i).unwrap_or(&MISSING_S);
            finger.tick_into(m, s, out);
        }
        &self.commands
    }

    /// The commands of the last tick, one per finger.
    pub fn commands(&self) -> &[Command] {
        &self.commands
    }

    /// Sets finger `index`'s tension-gauge offsets o_k, N (what gauge k reads at zero
    /// tension: reading = f_k + o_k), one per tendon; a hand file's `gauge_offset`s
    /// (`sinew_scenario::ForHand` sets them). No allocation.
    ///
    /// # Errors
    /// [`ControlError::WrongSignalLength`] for an unknown finger (`expected` 0) or not one
    /// offset per tendon; [`ControlError::InvalidGaugeOffset`] for a non-finite one.
    pub fn set_gauge_offsets(&mut self, index: usize, offsets: &[f64]) -> Result<(), ControlError> {
        let tendons = self.fingers.get(index).map_or(0, |f| f.tendons());
        if offsets.len() != tendons || tendons == 0 {
            return Err(ControlError::WrongSignalLength {
                signal: "gauge offsets",
                len: offsets.len(),
                expected: tendons,
            });
        }
        if let Some(tendon) = offsets.iter().position(|o| !o.is_finite()) {
            return Err(ControlError::InvalidGaugeOffset {
                finger: index,
                tendon,
                value: offsets[tendon],
            });
        }
        let stored = &mut self.gauge_offsets[index];
        *stored = [0.0; MAX_TENDONS];
        stored[..tendons].copy_from_slice(offsets);
        Ok(())
    }

    /// Finger `index`'s tension-gauge offsets, N (zeros past its tendons; `None` for an
    /// unknown finger).
    pub fn gauge_offsets(&self, index: usize) -> Option<&[f64; MAX_TENDONS]> {
        self.gauge_offsets.get(index)
    }

    /// Takes finger `index`'s gauge offsets out of a measurement's tensions read from its
    /// gauges: f_k ← reading_k − o_k. The one correction the closed loop and the hardware
    /// loop apply before [`tick`](Self::tick). Nothing for an unknown finger. No allocation.
    pub fn correct_tensions(&self, index: usize, measurement: &mut Measurement) {
        if let Some(o) = self.gauge_offsets.get(index) {
            for (f, o) in measurement.f.iter_mut().zip(o) {
                *f -= o;
            }
        }
    }
}

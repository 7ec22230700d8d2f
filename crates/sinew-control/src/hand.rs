//! A hand: one [`FingerController`] per finger, ticked together. (The controller of every
//! finger of a hand file, `for_hand`, is where hand files and controllers meet:
//! `sinew_scenario::ForHand`.)

use alloc::boxed::Box;
use alloc::string::String;
use alloc::vec::Vec;

use sinew_core::TendonMap;

use crate::{Command, ControlError, ControllerConfig, FingerController, Measurement, Setpoint};

/// One controller per finger of a hand; fingers may differ in joint count and law.
///
/// [`tick`](Self::tick) ticks every finger and writes their commands into storage allocated
/// at construction (the fingers' own [`FingerController::last_command`] is not used): it
/// never allocates and never panics. Fingers are addressed by index (the
/// order given at construction) or by name.
#[derive(Debug, Clone)]
pub struct HandController {
    names: Vec<String>,
    fingers: Vec<FingerController>,
    commands: Vec<Command>,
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
}

//! Where hand files and controllers meet: a [`HandController`] for the fingers of a loaded
//! [`Hand`] ([`ForHand`]). It lives here, not in sinew-control, so that the controllers do not
//! depend on the hand-file loader (and build without `std`).

use sinew_control::{ControlError, ControllerConfig, FingerController, HandController};
use sinew_urdf::{Finger, Hand};

/// Builds a [`HandController`] from a hand file's fingers. Implemented for
/// [`HandController`]: with this trait in scope, `HandController::for_hand(&hand, &configs)`
/// reads as before (the `sinew` facade re-exports it).
pub trait ForHand: Sized {
    /// The controller of every finger of `hand`, finger i configured by `configs[i]` (the
    /// hand file's order; each finger's tendon map from the file, so joint and tendon order
    /// cannot disagree). A finger with guide sites gets its routing
    /// ([`FingerController::with_routing`]): R(q) at every tick.
    ///
    /// # Errors
    /// [`ControlError::ConfigCount`] if `configs` has not one entry per finger; the first
    /// failing finger's error as [`ControlError::Finger`].
    fn for_hand(hand: &Hand, configs: &[ControllerConfig]) -> Result<Self, ControlError>;

    /// A hand from (finger of a hand file, configuration) pairs, in order: each controller
    /// is built from the finger's map, and from its routing when it has guide sites
    /// ([`FingerController::with_routing`]); each finger's gauge offsets are its tendons'
    /// `gauge_offset`s ([`sinew_urdf::Tendon::gauge_offset_or_default`],
    /// [`HandController::set_gauge_offsets`]), which the loops subtract from the readings.
    ///
    /// # Errors
    /// The first failing finger's error as [`ControlError::Finger`] (naming it), or
    /// [`ControlError::DuplicateFinger`].
    fn from_fingers<'a>(
        fingers: impl IntoIterator<Item = (&'a Finger, &'a ControllerConfig)>,
    ) -> Result<Self, ControlError>;
}

impl ForHand for HandController {
    fn for_hand(hand: &Hand, configs: &[ControllerConfig]) -> Result<Self, ControlError> {
        if configs.len() != hand.fingers().len() {
            return Err(ControlError::ConfigCount {
                given: configs.len(),
                fingers: hand.fingers().len(),
            });
        }
        Self::from_fingers(hand.fingers().iter().zip(configs))
    }

    fn from_fingers<'a>(
        fingers: impl IntoIterator<Item = (&'a Finger, &'a ControllerConfig)>,
    ) -> Result<Self, ControlError> {
        let fingers: Vec<(&Finger, &ControllerConfig)> = fingers.into_iter().collect();
        let built = (fingers.iter())
            .map(|&(f, config)| {
                let ctrl = match f.routing() {
                    Some(routing) => FingerController::with_routing(f.map(), routing, config),
                    None => FingerController::new(f.map(), config),
                };
                ctrl.map(|c| (f.name().to_owned(), c))
                    .map_err(|e| ControlError::Finger {
                        finger: f.name().to_owned(),
                        source: Box::new(e),
                    })
            })
            .collect::<Result<Vec<_>, ControlError>>()?;
        let mut hand = HandController::new(built)?;
        for (i, (f, _)) in fingers.iter().enumerate() {
            let offsets: Vec<f64> = f
                .tendons()
                .iter()
                .map(|t| t.gauge_offset_or_default())
                .collect();
            hand.set_gauge_offsets(i, &offsets)
                .map_err(|e| ControlError::Finger {
                    finger: f.name().to_owned(),
                    source: Box::new(e),
                })?;
        }
        Ok(hand)
    }
}

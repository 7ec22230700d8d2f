//! The identified values written into the hand file's text: only the changed `radius`,
//! `stiffness`, `conduit_friction` and `gauge_offset` values (and guide-site `xyz`) differ
//! (an attribute the file lacks is inserted after the tendon's `name`); every other byte is
//! kept.

use roxmltree::Document;
use sinew_urdf::{Hand, HandError, SINEW_NS};

use crate::fit::Identification;

/// Why the identified values cannot be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WriteError {
    /// The hand file does not load (before or after writing).
    #[error("the hand file does not load: {0}")]
    Hand(#[from] HandError),
    /// The guide sites cannot be written.
    #[error("the guide sites: {0}")]
    Sites(#[from] crate::sites::SiteFitError),
    /// The identification is of a finger the file does not have, or its tendons differ.
    #[error("the hand file has no finger `{finger}` with the identified tendons")]
    NoFinger {
        /// The finger.
        finger: String,
    },
}

/// A value for the file: 7 significant digits (radii to 0.1 µm at 1 mm and above,
/// stiffness to 0.1 ‰), shortest form.
pub fn format_value(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let digits = 7 - 1 - v.abs().log10().floor() as i32;
    let s = if digits > 0 {
        format!("{:.*}", digits as usize, v)
    } else {
        let p = 10f64.powi(-digits);
        format!("{}", (v / p).round() * p)
    };
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" { "0".into() } else { s }
}

/// `text` (the hand file `source_name`) with finger `id.finger`'s guide sites (if fitted),
/// determined radii, stiffness and friction, and gauge offsets (`gauge_offset`, when fitted
/// from at least the quasi-static rows the fit needs) replaced by the identified values.
///
/// The offsets written are the observable estimate, [`OffsetFit::value`]: along a
/// combination the log cannot determine ([`OffsetFit::unobservable`], internal tension at
/// rest) it is the minimum-norm one, i.e. zero along it, so the file's offsets then differ
/// from the truth by that combination. The log's tensions are taken as read through the
/// file's offsets (what `sinew simulate` and the hardware loop log: the readings with each
/// `gauge_offset` taken out), so the value written is the file's offset plus what the log
/// left over; identifying again from a log of the corrected hand refines it.
///
/// [`OffsetFit::value`]: crate::OffsetFit::value
/// [`OffsetFit::unobservable`]: crate::OffsetFit::unobservable
///
/// # Errors
/// [`WriteError`]: the file does not load, has no such finger, or does not load after the
/// edit.
pub fn write_hand(
    text: &str,
    source_name: &str,
    id: &Identification,
) -> Result<String, WriteError> {
    let no_finger = || WriteError::NoFinger {
        finger: id.finger.clone(),
    };
    // The guide sites first (their own write-back), then the rest on that text.
    let sited;
    let text = match &id.sites {
        Some(sf) => {
            let hand = Hand::from_str(text, source_name)?;
            let finger = hand.finger(&id.finger).ok_or_else(no_finger)?;
            sited = crate::sites::write_sites(text, finger, sf.link_xyz())?;
            sited.as_str()
        }
        None => text,
    };
    let hand = Hand::from_str(text, source_name)?;
    let finger = hand.finger(&id.finger).ok_or_else(no_finger)?;
    let names_match = finger.tendons().len() == id.tendons.len()
        && finger
            .tendons()
            .iter()
            .zip(&id.tendons)
            .all(|(a, b)| a.name() == b.name);
    if !names_match {
        return Err(no_finger());
    }
    // (byte range, replacement): a value replaced, or an empty range where to insert.
    let mut edits: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    let ranges = sinew_urdf::design::radius_ranges(text, &id.finger, finger.joints())
        .ok_or_else(no_finger)?;
    for (k, t) in id.tendons.iter().enumerate() {
        for (i, e) in t.radii.iter().enumerate() {
            if let (Some(e), Some(Some(range))) = (e, ranges.get(k).and_then(|r| r.get(i)))
                && e.determined
            {
                edits.push((range.clone(), format_value(e.value)));
            }
        }
    }
    let doc = Document::parse(text).map_err(|_| no_finger())?;
    let fnode = doc
        .descendants()
        .find(|n| {
            n.tag_name().namespace() == Some(SINEW_NS)
                && n.tag_name().name() == "finger"
                && n.attribute("name") == Some(id.finger.as_str())
        })
        .ok_or_else(no_finger)?;
    let tendons = fnode
        .children()
        .filter(|n| n.tag_name().namespace() == Some(SINEW_NS) && n.tag_name().name() == "tendon");
    // The offsets, when the torque balance had rows to fit them from.
    let offsets = id.offsets.as_ref().filter(|o| o.rows > 0);
    for (k, (node, t)) in tendons.zip(&id.tendons).enumerate() {
        let mut set = |attr: &str, v: String| {
            if let Some(a) = node.attributes().find(|a| a.name() == attr) {
                edits.push((a.range_value(), v));
            } else if let Some(a) = node.attributes().find(|a| a.name() == "name") {
                let end = a.range_value().end + 1;
                edits.push((end..end, format!(" {attr}=\"{v}\"")));
            }
        };
        if t.stiffness.determined {
            set("stiffness", format_value(t.stiffness.value));
        }
        if t.friction.determined {
            set("conduit_friction", format_value(t.friction.value.max(0.0)));
        }
        if let Some(o) = offsets
            .and_then(|o| o.value.get(k))
            .filter(|o| o.determined)
        {
            set("gauge_offset", format_value(o.value));
        }
    }
    // From the end, so that earlier ranges stay valid; insertions at one place keep their
    // order (the later one first).
    let mut order: Vec<usize> = (0..edits.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse((edits[i].0.start, i)));
    let mut out = text.to_string();
    for i in order {
        let (range, v) = &edits[i];
        out.replace_range(range.clone(), v);
    }
    Hand::from_str(&out, source_name)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::format_value;

    #[test]
    fn values_keep_seven_significant_digits() {
        assert_eq!(format_value(0.007998844123), "0.007998844");
        assert_eq!(format_value(-0.005), "-0.005");
        assert_eq!(format_value(20003.3417), "20003.34");
        assert_eq!(format_value(123456789.0), "123456800");
        assert_eq!(format_value(0.0), "0");
        assert_eq!(format_value(f64::NAN), "0");
        for v in [0.0123456789, 4.2426417, 18017.77] {
            let back: f64 = format_value(v).parse().unwrap();
            assert!((back / v - 1.0).abs() < 1e-6, "{v}");
        }
    }
}

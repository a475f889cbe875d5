//! Recordings: actuator commands and measured tip positions, in recording order; the ftdcr
//! format of opencr-mujoco and a documented generic CSV.

use crate::error::SensingError;
use cc_kinematics::Real;
use cc_kinematics::nalgebra::{UnitQuaternion, Vector3};
use std::path::Path;

/// One recording: commands of every actuator channel and the measured tip, sample by sample,
/// sorted by time. SI units (m, s).
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// Where it came from (file name), for messages.
    pub source: String,
    /// Time of each sample, s.
    pub timestamps: Vec<Real>,
    /// Pattern label of each sample (empty when the file has none).
    pub labels: Vec<String>,
    /// Name of each actuator channel (column), in file order.
    pub channels: Vec<String>,
    /// Commands (samples × channels), m, positive pulls.
    pub commands: Vec<Vec<Real>>,
    /// Measured tip (marker) positions, m, in the tracker's frame.
    pub tips: Vec<Vector3<Real>>,
    /// Measured tip orientations where the file has them (the fit does not use them yet).
    pub orientations: Option<Vec<UnitQuaternion<Real>>>,
}

/// The recording's pattern of a label: without a `rep<k>_` prefix and a `_hold` suffix
/// (`rep2_seg1_dir60_hold` → `seg1_dir60`).
pub fn pattern(label: &str) -> String {
    let mut s = label;
    if let Some(rest) = s.strip_prefix("rep")
        && let Some(i) = rest.find('_')
        && rest[..i].chars().all(|c| c.is_ascii_digit())
        && i > 0
    {
        s = &rest[i + 1..];
    }
    s.strip_suffix("_hold").unwrap_or(s).to_owned()
}

/// The pattern's family: without its direction (`_dir60`) and the tendon of a pull
/// (`tendon3_id5_pull` → `pull`).
pub fn family(label: &str) -> String {
    let p = pattern(label);
    if p.contains("_pull") && p.starts_with("tendon") {
        return "pull".into();
    }
    match p.rfind("_dir") {
        Some(i) if p[i + 4..].chars().all(|c| c.is_ascii_digit()) && i + 4 < p.len() => {
            p[..i].to_owned()
        }
        _ => p,
    }
}

fn csv_error(source: &str, what: impl std::fmt::Display) -> SensingError {
    SensingError::Csv(format!("{source}: {what}"))
}

impl Recording {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.timestamps.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.timestamps.is_empty()
    }

    /// Reads the ftdcr format of opencr-mujoco: columns `timestamp` (s), `pattern_label`,
    /// `servo_<id>_mm` (one per servo, tendon displacement in mm, positive pulls) and
    /// `tip_x, tip_y, tip_z` (mm). Converted to metres; sorted by time.
    ///
    /// # Errors
    /// [`SensingError::Io`] for an unreadable file, [`SensingError::Csv`] naming the row and
    /// column of a malformed or non-finite value or a missing column.
    pub fn read_ftdcr(path: impl AsRef<Path>) -> Result<Self, SensingError> {
        Self::read_with(path.as_ref(), Format::Ftdcr)
    }

    /// Reads the generic format (see the [module docs](crate::calibrate)): `timestamp` (s),
    /// optional `pattern_label`, actuator columns ending in `_m` (m, positive pulls), `tip_x_m,
    /// tip_y_m, tip_z_m` (m) and optionally `qw, qx, qy, qz` (the tip frame's orientation).
    ///
    /// # Errors
    /// As [`Self::read_ftdcr`].
    pub fn read_csv(path: impl AsRef<Path>) -> Result<Self, SensingError> {
        Self::read_with(path.as_ref(), Format::Generic)
    }

    /// Reads either format, telling them apart by the header (`servo_*_mm` columns: ftdcr).
    ///
    /// # Errors
    /// As [`Self::read_ftdcr`].
    pub fn read_any(path: impl AsRef<Path>) -> Result<Self, SensingError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| SensingError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let first = text.lines().next().unwrap_or("");
        let format = if first.split(',').any(|h| h.trim().ends_with("_mm")) {
            Format::Ftdcr
        } else {
            Format::Generic
        };
        Self::parse(&text, &path.display().to_string(), format)
    }

    fn read_with(path: &Path, format: Format) -> Result<Self, SensingError> {
        let text = std::fs::read_to_string(path).map_err(|source| SensingError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string(), format)
    }

    /// Parses CSV text of either format (see [`Self::read_ftdcr`], [`Self::read_csv`]).
    ///
    /// # Errors
    /// As [`Self::read_ftdcr`].
    pub fn parse(text: &str, source: &str, format: Format) -> Result<Self, SensingError> {
        let mut rd = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let head: Vec<String> = rd
            .headers()
            .map_err(|e| csv_error(source, e))?
            .iter()
            .map(str::to_owned)
            .collect();
        let find = |name: &str| head.iter().position(|h| h == name);
        let (scale, tip_names) = match format {
            Format::Ftdcr => (1e-3, ["tip_x", "tip_y", "tip_z"]),
            Format::Generic => (1.0, ["tip_x_m", "tip_y_m", "tip_z_m"]),
        };
        let act = |h: &str| match format {
            Format::Ftdcr => h.starts_with("servo_") && h.ends_with("_mm"),
            Format::Generic => h.ends_with("_m") && !h.starts_with("tip_"),
        };
        let t_col = find("timestamp").ok_or_else(|| csv_error(source, "no `timestamp` column"))?;
        let l_col = find("pattern_label");
        let tip_cols: Vec<usize> = tip_names
            .iter()
            .map(|n| find(n).ok_or_else(|| csv_error(source, format!("no `{n}` column"))))
            .collect::<Result<_, _>>()?;
        let act_cols: Vec<usize> = (0..head.len()).filter(|&i| act(&head[i])).collect();
        if act_cols.is_empty() {
            return Err(csv_error(source, "no actuator columns"));
        }
        let quat_cols: Option<Vec<usize>> =
            ["qw", "qx", "qy", "qz"].iter().map(|n| find(n)).collect();
        let mut rows: Vec<Row> = Vec::new();
        for (r, rec) in rd.records().enumerate() {
            let rec = rec.map_err(|e| csv_error(source, e))?;
            let line = r + 2;
            let num = |c: usize| -> Result<Real, SensingError> {
                let s = rec.get(c).unwrap_or("");
                let v: Real = s.parse().map_err(|_| {
                    csv_error(
                        source,
                        format!("row {line}, column `{}`: {s:?} is not a number", head[c]),
                    )
                })?;
                if !v.is_finite() {
                    return Err(csv_error(
                        source,
                        format!("row {line}, column `{}`: {v} is not finite", head[c]),
                    ));
                }
                Ok(v)
            };
            let t = num(t_col)?;
            let label = l_col.and_then(|c| rec.get(c)).unwrap_or("").to_owned();
            let cmd = act_cols
                .iter()
                .map(|&c| num(c).map(|v| v * scale))
                .collect::<Result<Vec<_>, _>>()?;
            let tip = Vector3::new(num(tip_cols[0])?, num(tip_cols[1])?, num(tip_cols[2])?) * scale;
            let quat = match &quat_cols {
                Some(q) => {
                    let (w, x, y, z) = (num(q[0])?, num(q[1])?, num(q[2])?, num(q[3])?);
                    let norm = (w * w + x * x + y * y + z * z).sqrt();
                    if (norm - 1.0).abs() > 1e-3 {
                        return Err(csv_error(
                            source,
                            format!("row {line}: quaternion norm {norm} is not 1"),
                        ));
                    }
                    Some(UnitQuaternion::from_quaternion(
                        cc_kinematics::nalgebra::Quaternion::new(w, x, y, z),
                    ))
                }
                None => None,
            };
            rows.push((t, label, cmd, tip, quat));
        }
        if rows.is_empty() {
            return Err(SensingError::Empty { what: "recording" });
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        let has_q = quat_cols.is_some();
        let mut out = Self {
            source: source.to_owned(),
            timestamps: Vec::with_capacity(rows.len()),
            labels: Vec::with_capacity(rows.len()),
            channels: act_cols.iter().map(|&c| head[c].clone()).collect(),
            commands: Vec::with_capacity(rows.len()),
            tips: Vec::with_capacity(rows.len()),
            orientations: has_q.then(Vec::new),
        };
        for (t, l, c, p, q) in rows {
            out.timestamps.push(t);
            out.labels.push(l);
            out.commands.push(c);
            out.tips.push(p);
            if let (Some(o), Some(q)) = (out.orientations.as_mut(), q) {
                o.push(q);
            }
        }
        Ok(out)
    }

    /// The samples whose label satisfies `keep`, as a new recording.
    pub fn filter(&self, mut keep: impl FnMut(&str) -> bool) -> Self {
        let idx: Vec<usize> = (0..self.len()).filter(|&i| keep(&self.labels[i])).collect();
        Self {
            source: self.source.clone(),
            timestamps: idx.iter().map(|&i| self.timestamps[i]).collect(),
            labels: idx.iter().map(|&i| self.labels[i].clone()).collect(),
            channels: self.channels.clone(),
            commands: idx.iter().map(|&i| self.commands[i].clone()).collect(),
            tips: idx.iter().map(|&i| self.tips[i]).collect(),
            orientations: self
                .orientations
                .as_ref()
                .map(|o| idx.iter().map(|&i| o[i]).collect()),
        }
    }

    /// The identifier of channel `c`: the last run of digits in its name (`servo_4_mm` → `4`),
    /// or the whole name.
    pub fn channel_id(&self, c: usize) -> String {
        let name = &self.channels[c];
        let mut runs = name
            .split(|ch: char| !ch.is_ascii_digit())
            .filter(|s| !s.is_empty());
        runs.next_back().map_or_else(|| name.clone(), str::to_owned)
    }

    /// Writes the generic format (metres), the format [`Self::read_csv`] reads.
    ///
    /// # Errors
    /// [`SensingError::Io`] when the file cannot be written.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), SensingError> {
        use std::fmt::Write as _;
        let mut s = String::from("timestamp,pattern_label");
        for c in &self.channels {
            let base = c
                .strip_suffix("_mm")
                .or_else(|| c.strip_suffix("_m"))
                .unwrap_or(c);
            let _ = write!(s, ",{base}_m");
        }
        s.push_str(",tip_x_m,tip_y_m,tip_z_m\n");
        for i in 0..self.len() {
            let _ = write!(s, "{},{}", self.timestamps[i], self.labels[i]);
            for v in &self.commands[i] {
                let _ = write!(s, ",{v}");
            }
            let p = self.tips[i];
            let _ = writeln!(s, ",{},{},{}", p.x, p.y, p.z);
        }
        let path = path.as_ref();
        std::fs::write(path, s).map_err(|source| SensingError::Io {
            path: path.display().to_string(),
            source,
        })
    }
}

/// One parsed row: time, label, commands, tip, orientation.
type Row = (
    Real,
    String,
    Vec<Real>,
    Vector3<Real>,
    Option<UnitQuaternion<Real>>,
);

/// The file formats [`Recording`] reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// opencr-mujoco's ftdcr recordings (mm).
    Ftdcr,
    /// The generic format of this crate (m).
    Generic,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_and_families() {
        assert_eq!(pattern("rep2_seg1_dir60_hold"), "seg1_dir60");
        assert_eq!(family("rep2_seg1_dir60_hold"), "seg1");
        assert_eq!(family("rep1_tendon3_id5_pull"), "pull");
        assert_eq!(family("rep1_all3_scurve_dir300"), "all3_scurve");
        assert_eq!(pattern("seg1_circle"), "seg1_circle");
    }

    #[test]
    fn generic_csv_round_trips_and_errors_name_the_cell() {
        let text = "timestamp,pattern_label,a_m,b_m,tip_x_m,tip_y_m,tip_z_m\n2,p,0.002,0.003,0.1,0.2,0.3\n1,p,0.001,0,0,0,0.2\n";
        let r = Recording::parse(text, "t.csv", Format::Generic).unwrap();
        assert_eq!(r.timestamps, vec![1.0, 2.0]);
        assert_eq!(r.channels, vec!["a_m", "b_m"]);
        assert_eq!(r.commands[1], vec![0.002, 0.003]);
        let bad = text.replace("0.003", "x");
        let e = Recording::parse(&bad, "t.csv", Format::Generic)
            .unwrap_err()
            .to_string();
        assert!(e.contains("row 2") && e.contains("b_m"), "{e}");
        let nan = text.replace("0.003", "NaN");
        let e = Recording::parse(&nan, "t.csv", Format::Generic)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not finite"), "{e}");
        let e = Recording::parse("timestamp,a_m\n1,2\n", "t.csv", Format::Generic)
            .unwrap_err()
            .to_string();
        assert!(e.contains("tip_x_m"), "{e}");
    }
}

//! A study's workspace task (`[task.workspace]`, docs/studies.md): each design's
//! constant-orientation workspace on one grid, its volume and inside fraction the
//! metrics `workspace_volume_m3` and `workspace_inside_fraction`.

use pgk_params::Convention;

use super::{Field, Workspace, WorkspaceGrid};
use crate::error::{Error, Result};
use crate::robot_file::RobotDescription;
use crate::sizing::RunSizing;

/// The grid and threshold of a workspace task; the orientation is `rpy`, as a pose
/// grid's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorkspaceTask {
    /// The grid (angles in rad).
    pub grid: WorkspaceGrid,
    /// The conditioning threshold (0: none).
    pub min_inverse_condition: f64,
}

/// The keys of a `[task.workspace]` table.
const KEYS: &str = "box, step, orientation_deg, min_inverse_condition";

fn bad(file: &str, key: String, message: String) -> Error {
    Error::Key {
        file: file.to_owned(),
        line: None,
        key,
        leg: None,
        message,
    }
}

/// `N` numbers, or what is wrong.
fn numbers<const N: usize>(v: &toml::Value) -> std::result::Result<[f64; N], String> {
    let number = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    let items = v
        .as_array()
        .ok_or_else(|| format!("expected an array of {N} numbers"))?;
    if items.len() != N {
        return Err(format!("expected {N} numbers, got {}", items.len()));
    }
    let mut out = [0.0; N];
    for (k, item) in items.iter().enumerate() {
        out[k] = number(item).ok_or_else(|| format!("element {}: expected a number", k + 1))?;
    }
    Ok(out)
}

impl WorkspaceTask {
    /// The task of the table `v` (the study file `file`'s `<where_>.workspace`), checked
    /// as `pgk workspace` checks its flags, each error naming the key.
    pub fn parse(v: toml::Value, file: &str, where_: &str) -> Result<WorkspaceTask> {
        let at = |k: &str| format!("{where_}.workspace.{k}");
        let toml::Value::Table(mut t) = v else {
            return Err(bad(
                file,
                format!("{where_}.workspace"),
                format!("expected a table of {KEYS}"),
            ));
        };
        let b = t
            .remove("box")
            .ok_or_else(|| {
                bad(
                    file,
                    at("box"),
                    "missing: [X0, X1, Y0, Y1, Z0, Z1] (m)".into(),
                )
            })
            .and_then(|v| numbers::<6>(&v).map_err(|m| bad(file, at("box"), m)))?;
        let step = match t.remove("step") {
            Some(v) => v
                .as_float()
                .or_else(|| v.as_integer().map(|i| i as f64))
                .ok_or_else(|| bad(file, at("step"), "expected a number (m)".into()))?,
            None => return Err(bad(file, at("step"), "missing: the cells' side (m)".into())),
        };
        let orientation = match t.remove("orientation_deg") {
            Some(v) => numbers::<3>(&v).map_err(|m| bad(file, at("orientation_deg"), m))?,
            None => [0.0; 3],
        };
        let min_inverse_condition = match t.remove("min_inverse_condition") {
            Some(v) => v
                .as_float()
                .or_else(|| v.as_integer().map(|i| i as f64))
                .ok_or_else(|| {
                    bad(
                        file,
                        at("min_inverse_condition"),
                        "expected a number".into(),
                    )
                })?,
            None => 0.0,
        };
        if let Some(k) = t.keys().next() {
            return Err(bad(
                file,
                at(k),
                format!("unknown key; expected one of {KEYS}"),
            ));
        }
        let task = WorkspaceTask {
            grid: WorkspaceGrid {
                orientation: orientation.map(f64::to_radians),
                bounds: [[b[0], b[1]], [b[2], b[3]], [b[4], b[5]]],
                step,
            },
            min_inverse_condition,
        };
        let key = |f: Field| f.key().to_owned();
        let named = |e: Error| match e {
            Error::Workspace { field, message } => bad(file, at(&field), message),
            other => other,
        };
        task.grid.check(&key).map_err(named)?;
        super::grid::check_threshold(min_inverse_condition, &key).map_err(named)?;
        Ok(task)
    }

    /// The metrics of the design `robot` ([`RunSizing::of_workspace`]), or why its
    /// workspace cannot be computed (its joints' home pose out of reach).
    pub fn sizing(&self, robot: &RobotDescription) -> Result<RunSizing> {
        let key = |f: Field| format!("workspace.{}", f.key());
        let w = Workspace::new(
            &robot.design.params(),
            Convention::Rpy,
            &robot.envelopes,
            &robot.stiffness,
            &self.grid,
            self.min_inverse_condition,
            &key,
        )?;
        let s = w.scan(|_, _| Ok::<(), Error>(()), |_| {})?;
        Ok(RunSizing::of_workspace(&s))
    }
}

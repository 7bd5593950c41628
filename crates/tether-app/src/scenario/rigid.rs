//! `[lead.rigid]` / `[follower.rigid]` and their `aero` tables: a rigid end
//! body (`tether_core::config::RigidBodyConfig`). Angles are read in
//! degrees and given to the engine in radians.

use std::path::Path;

use toml_edit::Item;

use tether_core::config::{BodyAeroConfig, RigidBodyConfig};

use super::engine_errors::Info;
use super::errors::{At, ErrorKind, Problem};
use super::read::{self, Tab};
use super::schema;
use super::spans::position;
use super::units::{Quantity as Q, Units};

fn keys(table: &str) -> Vec<&'static str> {
    schema::table_keys(table)
        .unwrap_or_default()
        .iter()
        .map(|k| k.name)
        .collect()
}

struct Ctx<'a> {
    units: Units,
    info: &'a mut Info,
}

impl Ctx<'_> {
    fn vector(&mut self, t: &Tab, key: &str, n: usize, q: Q) -> Result<Option<Vec<f64>>, Problem> {
        let v = t.numbers(key, n)?;
        if v.is_some() {
            self.info.labels.push((t.key(key), q.unit(self.units)));
        }
        let f = q.to_si(self.units);
        Ok(v.map(|v| v.into_iter().map(|x| x * f).collect()))
    }

    fn vec3(&mut self, t: &Tab, key: &str, q: Q) -> Result<Option<[f64; 3]>, Problem> {
        Ok(self.vector(t, key, 3, q)?.map(|v| [v[0], v[1], v[2]]))
    }

    fn qty(&mut self, t: &Tab, key: &str, q: Q) -> Result<f64, Problem> {
        let v = t.number(key)?.ok_or_else(|| t.missing(key, ""))?;
        self.info.labels.push((t.key(key), q.unit(self.units)));
        Ok(v * q.to_si(self.units))
    }
}

/// Reads `rigid` of body table `body`; `None` when absent.
pub(crate) fn rigid(
    body: &Tab,
    units: Units,
    base_dir: &Path,
    info: &mut Info,
) -> Result<Option<RigidBodyConfig>, Problem> {
    if !body.has("rigid") {
        return Ok(None);
    }
    let t = body.child("rigid")?;
    t.check_keys(&keys(&t.path))?;
    let mut c = Ctx { units, info };
    let principal = c
        .vec3(&t, "inertia", Q::MomentOfInertia)?
        .ok_or_else(|| t.missing("inertia", " (the principal moments [Ixx, Iyy, Izz])"))?;
    let [ixy, ixz, iyz] = c
        .vec3(&t, "products", Q::MomentOfInertia)?
        .unwrap_or([0.0; 3]);
    let [ixx, iyy, izz] = principal;
    let attitude = match (t.has("attitude"), t.has("yaw_pitch_roll")) {
        (true, true) => {
            return Err(Problem::named(
                ErrorKind::Conflict,
                &t.key("yaw_pitch_roll"),
                format!(
                    "give either `attitude` or `yaw_pitch_roll` in [{}], not both",
                    t.path
                ),
                At::Key(t.key("yaw_pitch_roll")),
            ))
        }
        (true, false) => {
            let q = t.numbers("attitude", 4)?.unwrap_or_default();
            [q[0], q[1], q[2], q[3]]
        }
        (false, true) => {
            let [y, p, r] = c
                .vec3(&t, "yaw_pitch_roll", Q::AngleDeg)?
                .unwrap_or([0.0; 3]);
            RigidBodyConfig::from_yaw_pitch_roll(y.to_radians(), p.to_radians(), r.to_radians())
        }
        (false, false) => [1.0, 0.0, 0.0, 0.0],
    };
    let config = RigidBodyConfig {
        inertia_kg_m2: [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]],
        attachment_m: c.vec3(&t, "attachment", Q::Length)?.unwrap_or([0.0; 3]),
        attitude,
        angular_velocity_rad_s: c
            .vec3(&t, "angular_velocity", Q::AngularRate)?
            .unwrap_or([0.0; 3]),
        aero: aero(&t, &mut c, base_dir)?,
    };
    Ok(Some(config))
}

/// A grid table at `key`: an array of `rows` arrays of `cols` numbers, or a
/// flat array of `rows × cols` numbers (Mach major).
fn grid(t: &Tab, key: &str, rows: usize, cols: usize) -> Result<Vec<f64>, Problem> {
    let item = t.get(key).ok_or_else(|| t.missing(key, ""))?;
    let path = t.key(key);
    let Some(array) = item.as_array() else {
        return read::numbers(item, &path, Some(rows * cols));
    };
    if array.iter().all(|v| v.as_array().is_none()) {
        return read::numbers(item, &path, Some(rows * cols));
    }
    if array.len() != rows {
        return Err(Problem::value(
            ErrorKind::Invalid,
            &path,
            format!(
                "expected {rows} rows (one per Mach number), found {}",
                array.len()
            ),
        ));
    }
    let mut out = Vec::with_capacity(rows * cols);
    for (i, row) in array.iter().enumerate() {
        let row = Item::Value(row.clone());
        out.extend(read::numbers(&row, &format!("{path}[{i}]"), Some(cols))?);
    }
    Ok(out)
}

fn aero(rigid: &Tab, c: &mut Ctx, base_dir: &Path) -> Result<Option<BodyAeroConfig>, Problem> {
    if !rigid.has("aero") {
        return Ok(None);
    }
    let t = rigid.child("aero")?;
    t.check_keys(&keys(&t.path))?;
    let reference_area_m2 = c.qty(&t, "area", Q::Area)?;
    let reference_length_m = c.qty(&t, "length", Q::Length)?;
    let reference_point_m = c
        .vec3(&t, "reference_point", Q::Length)?
        .unwrap_or([0.0; 3]);
    let (mach, alpha_deg, ca, cn, cm) = match t.string("table")? {
        Some(file) => {
            for k in ["mach", "alpha", "ca", "cn", "cm"] {
                if t.has(k) {
                    return Err(Problem::named(
                        ErrorKind::Conflict,
                        &t.key(k),
                        format!("give the coefficients either in `table` ('{file}') or inline, not both"),
                        At::Key(t.key(k)),
                    ));
                }
            }
            csv_grid(&base_dir.join(file), &t.key("table"))?
        }
        None => {
            let list = |k: &str| match t.get(k) {
                Some(i) => read::numbers(i, &t.key(k), None),
                None => Err(t.missing(k, "")),
            };
            let mach = list("mach")?;
            let alpha = list("alpha")?;
            let (r, k) = (mach.len(), alpha.len());
            (
                mach,
                alpha,
                grid(&t, "ca", r, k)?,
                grid(&t, "cn", r, k)?,
                grid(&t, "cm", r, k)?,
            )
        }
    };
    let per_mach = |k: &str| match t.get(k) {
        Some(i) => read::numbers(i, &t.key(k), Some(mach.len())),
        None => Ok(Vec::new()),
    };
    let cmq = per_mach("cmq")?;
    if cmq.is_empty() {
        return Err(t.missing("cmq", " (C_mq + C_malphadot per Mach, per rad)"));
    }
    let clp = per_mach("clp")?;
    Ok(Some(BodyAeroConfig {
        reference_area_m2,
        reference_length_m,
        reference_point_m,
        mach,
        alpha_rad: alpha_deg.iter().map(|a| a.to_radians()).collect(),
        ca,
        cn,
        cm,
        cmq,
        clp,
    }))
}

type Grid = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

/// Reads a CSV aerodynamic table: a header naming the columns
/// `mach,alpha,ca,cn,cm` (any order; alpha in degrees), one row per grid
/// point, every (Mach, alpha) pair of the grid exactly once.
fn csv_grid(path: &Path, key: &str) -> Result<Grid, Problem> {
    let file = path.display().to_string();
    let bytes = crate::input::read_capped(path, crate::input::TEXT_LIMIT_BYTES).map_err(|e| {
        Problem::value(
            ErrorKind::Io,
            key,
            format!("cannot read aerodynamic table '{file}': {e}"),
        )
    })?;
    let text = String::from_utf8(bytes).map_err(|_| {
        Problem::value(
            ErrorKind::Invalid,
            key,
            format!("aerodynamic table '{file}' is not UTF-8 text"),
        )
    })?;
    let at = |byte: usize, message: String| {
        Problem::named(
            ErrorKind::Invalid,
            key,
            format!("aerodynamic table '{file}': {message}"),
            At::File {
                file: file.clone(),
                position: Box::new(position(&text, byte..byte)),
            },
        )
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    const COLUMNS: [&str; 5] = ["mach", "alpha", "ca", "cn", "cm"];
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| at(0, format!("invalid CSV: {e}")))?
        .iter()
        .map(|s| s.to_ascii_lowercase())
        .collect();
    let mut index = [0usize; 5];
    for (k, c) in COLUMNS.iter().enumerate() {
        index[k] = header.iter().position(|h| h == c).ok_or_else(|| {
            at(
                0,
                format!(
                    "expected a header naming the columns {}, found `{}`",
                    COLUMNS.join(","),
                    header.join(",")
                ),
            )
        })?;
    }
    let mut rows: Vec<[f64; 5]> = Vec::new();
    for (row, record) in reader.records().enumerate() {
        let record = record.map_err(|e| {
            let b = e.position().map_or(0, |p| p.byte() as usize);
            at(b, format!("invalid CSV: {e}"))
        })?;
        let start = record.position().map_or(0, |p| p.byte() as usize);
        let mut v = [0.0; 5];
        for (k, &i) in index.iter().enumerate() {
            let s = record.get(i).unwrap_or("");
            v[k] = s
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    at(
                        start,
                        format!(
                            "data row {row}, column {}: expected a finite number, found `{s}`",
                            COLUMNS[k]
                        ),
                    )
                })?;
        }
        rows.push(v);
    }
    let sorted_unique = |k: usize| {
        let mut v: Vec<f64> = rows.iter().map(|r| r[k]).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (mach, alpha) = (sorted_unique(0), sorted_unique(1));
    let (nm, na) = (mach.len(), alpha.len());
    let mut table = vec![[f64::NAN; 3]; nm * na];
    for r in &rows {
        let i = mach.partition_point(|m| *m < r[0]);
        let j = alpha.partition_point(|a| *a < r[1]);
        let cell = &mut table[i * na + j];
        if !cell[0].is_nan() {
            return Err(at(
                0,
                format!("the point Mach {}, alpha {} deg appears twice", r[0], r[1]),
            ));
        }
        *cell = [r[2], r[3], r[4]];
    }
    if let Some(k) = table.iter().position(|c| c[0].is_nan()) {
        return Err(at(
            0,
            format!(
                "the grid of {nm} Mach numbers x {na} angles lacks the point Mach {}, alpha {} deg",
                mach[k / na],
                alpha[k % na]
            ),
        ));
    }
    let col = |c: usize| table.iter().map(|x| x[c]).collect::<Vec<_>>();
    Ok((mach, alpha, col(0), col(1), col(2)))
}

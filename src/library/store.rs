//! The style library: SQLite, with the schema in `migrations/` (embedded, applied by
//! rusqlite_migration), WAL, foreign keys and a busy timeout on every connection.
//!
//! Every write is one transaction (taken `IMMEDIATE`, so two processes adding at once queue
//! rather than fail), so a process killed in the middle leaves what it had committed and
//! nothing half-written. Queries rank on descriptor columns held beside each feature set and
//! decode only the blob of the feature set they return.

use std::path::Path;

use include_dir::{Dir, include_dir};
use rusqlite::{Connection, OptionalExtension, TransactionBehavior, params};
use rusqlite_migration::Migrations;
use serde::Serialize;
use sha2::{Digest, Sha256};

use crate::library::descriptors::{Descriptors, distance};
use crate::motion::skeleton::Skeleton;
use crate::style::codec::{self, CodecError};
use crate::style::features::StyleFeatures;

static MIGRATIONS_DIR: Dir = include_dir!("$CARGO_MANIFEST_DIR/migrations");

/// How long a connection waits for another process's write to finish.
const BUSY_TIMEOUT_MS: u32 = 30_000;

/// Why a store operation failed; `operation` says which.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{operation}: {cause}")]
    Sqlite {
        operation: String,
        cause: rusqlite::Error,
    },
    #[error("{operation}: {cause}")]
    Migration {
        operation: String,
        cause: rusqlite_migration::Error,
    },
    #[error(
        "{path} has schema version {found}, newer than this styledb knows ({known}): upgrade styledb to use it"
    )]
    TooNew {
        path: String,
        found: i64,
        known: i64,
    },
    #[error("feature {id}: {cause}")]
    Codec { id: i64, cause: CodecError },
    #[error(
        "{path} has schema version {found}, older than this styledb's {known}: open it as a library first, which migrates it"
    )]
    OldBundle {
        path: String,
        found: i64,
        known: i64,
    },
    #[error("no feature set with id {0}")]
    NotFound(i64),
    #[error("no feature sets of style '{style}'; the library has: {available}")]
    NoStyle { style: String, available: String },
}

/// How often [`Store::open`] retries after losing a race with another process.
const OPEN_RETRIES: usize = 20;

impl StoreError {
    /// Whether the error comes from another process holding the database at that moment.
    fn is_contention(&self) -> bool {
        let text = match self {
            StoreError::Sqlite { cause, .. } => cause.to_string(),
            StoreError::Migration { cause, .. } => cause.to_string(),
            _ => return false,
        };
        text.contains("locked") || text.contains("busy") || text.contains("already exists")
    }
}

fn sql(operation: &str) -> impl FnOnce(rusqlite::Error) -> StoreError + '_ {
    move |source| StoreError::Sqlite {
        operation: operation.to_string(),
        cause: source,
    }
}

/// The schema versions this build knows.
pub fn known_schema_version() -> i64 {
    MIGRATIONS_DIR.dirs().count() as i64
}

/// The schema version of the database open on `conn` and this build's, refusing a database
/// from a newer styledb.
fn schema_versions(conn: &Connection, name: &str) -> Result<(i64, i64), StoreError> {
    let found: i64 = conn
        .pragma_query_value(None, "user_version", |r| r.get(0))
        .map_err(sql(&format!("reading the schema version of {name}")))?;
    let known = known_schema_version();
    if found > known {
        return Err(StoreError::TooNew {
            path: name.to_string(),
            found,
            known,
        });
    }
    Ok((found, known))
}

/// Records a motion unless one with its content hash is there (`?1` is the hash).
const INSERT_MOTION: &str = "INSERT OR IGNORE INTO motions (content_hash, name, source_path,
    skeleton_signature, frames, frame_rate, keytimes, cyclic, action, speed, direction_x,
    direction_z, primary_effector, activity)
    VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)";

const FIND_MOTION: &str = "SELECT id FROM motions WHERE content_hash = ?1";

fn migrations() -> Migrations<'static> {
    Migrations::from_directory(&MIGRATIONS_DIR).expect("the embedded migrations are well formed")
}

/// A motion as the library records it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MotionRecord {
    /// SHA-256 of the file's bytes.
    pub content_hash: String,
    pub name: String,
    pub source_path: Option<String>,
    /// SHA-256 of the joint names and parents: equal for motions on the same skeleton.
    pub skeleton_signature: String,
    pub frames: usize,
    pub frame_rate: f64,
    pub keytimes: Vec<usize>,
    pub descriptors: Descriptors,
}

/// Hex SHA-256 of `bytes`.
pub fn content_hash(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// A skeleton's signature: its joint names and parents, hashed.
pub fn skeleton_signature(skeleton: &Skeleton) -> String {
    let mut text = String::new();
    for (name, parent) in skeleton.names().iter().zip(skeleton.parents()) {
        text.push_str(name);
        text.push('\u{1f}');
        text.push_str(&parent.map_or("-".into(), |p| p.to_string()));
        text.push('\n');
    }
    content_hash(text.as_bytes())
}

/// One stored feature set, without its blob.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FeatureRow {
    pub id: i64,
    pub style: String,
    pub base: String,
    pub reference: String,
    pub codec_version: i64,
    pub created_at: String,
    pub notes: Option<String>,
    pub tags: Option<String>,
    pub cyclic: bool,
    pub action: Option<String>,
    pub speed: f64,
    pub direction: [f64; 2],
    pub primary_effector: Option<usize>,
    pub bytes: i64,
}

/// The result of [`Store::add`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Added {
    pub id: i64,
    /// The same style, base and reference were already stored (nothing was written).
    pub existed: bool,
}

/// One candidate of a query, with its distance broken down.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Ranked {
    pub id: i64,
    pub distance: f64,
    pub descriptors: Descriptors,
    pub base: String,
}

/// What [`Store::check`] found.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct CheckReport {
    pub schema_version: i64,
    pub integrity: Vec<String>,
    pub foreign_key_violations: usize,
    pub features: usize,
    /// Feature ids whose blob does not decode, with why.
    pub bad_blobs: Vec<(i64, String)>,
}

impl CheckReport {
    pub fn is_ok(&self) -> bool {
        self.integrity == ["ok"] && self.foreign_key_violations == 0 && self.bad_blobs.is_empty()
    }
}

/// An open style library.
pub struct Store {
    conn: Connection,
    path: String,
}

impl Store {
    /// Opens (creating if needed) and upgrades the library at `path`.
    ///
    /// # Errors
    /// [`StoreError::TooNew`] for a database written by a newer styledb; SQLite and migration
    /// errors naming the operation.
    pub fn open(path: impl AsRef<Path>) -> Result<Store, StoreError> {
        // Two processes creating one library race for its first migration and for the switch
        // to WAL; the loser sees "locked" or "already exists" and simply tries again.
        let mut attempt = 0;
        loop {
            match Store::open_once(path.as_ref()) {
                Err(e) if attempt < OPEN_RETRIES && e.is_contention() => {
                    attempt += 1;
                    std::thread::sleep(std::time::Duration::from_millis(20 * attempt as u64));
                }
                other => return other,
            }
        }
    }

    fn open_once(path: &Path) -> Result<Store, StoreError> {
        let name = path.display().to_string();
        let mut conn = Connection::open(path).map_err(sql(&format!("opening {name}")))?;
        conn.busy_timeout(std::time::Duration::from_millis(BUSY_TIMEOUT_MS.into()))
            .map_err(sql("setting the busy timeout"))?;
        conn.pragma_update(None, "journal_mode", "WAL")
            .map_err(sql("switching to WAL"))?;
        conn.pragma_update(None, "foreign_keys", "ON")
            .map_err(sql("enabling foreign keys"))?;
        conn.pragma_update(None, "synchronous", "NORMAL")
            .map_err(sql("setting synchronous"))?;
        let (found, known) = schema_versions(&conn, &name)?;
        if found < known {
            migrations()
                .to_latest(&mut conn)
                .map_err(|source| StoreError::Migration {
                    operation: format!("upgrading {name} from schema {found} to {known}"),
                    cause: source,
                })?;
        }
        Ok(Store { conn, path: name })
    }

    pub fn path(&self) -> &str {
        &self.path
    }

    /// The schema version of the open database.
    ///
    /// # Errors
    /// A SQLite error.
    pub fn schema_version(&self) -> Result<i64, StoreError> {
        self.conn
            .pragma_query_value(None, "user_version", |r| r.get(0))
            .map_err(sql("reading the schema version"))
    }

    /// Stores a feature set with its two motions, in one transaction. The same style, base
    /// and reference (by content) a second time writes nothing and says so.
    ///
    /// # Errors
    /// SQLite errors naming the operation.
    pub fn add(
        &mut self,
        style: &str,
        base: &MotionRecord,
        reference: &MotionRecord,
        features: &StyleFeatures,
        notes: Option<&str>,
    ) -> Result<Added, StoreError> {
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(sql("starting the add transaction"))?;
        let base_id = upsert_motion(&tx, base)?;
        let reference_id = upsert_motion(&tx, reference)?;
        let existing: Option<i64> = tx
            .query_row(
                "SELECT id FROM features WHERE style = ?1 AND base_id = ?2 AND reference_id = ?3",
                params![style, base_id, reference_id],
                |r| r.get(0),
            )
            .optional()
            .map_err(sql("looking for the same pair"))?;
        if let Some(id) = existing {
            return Ok(Added { id, existed: true });
        }
        let d = &base.descriptors;
        tx.execute(
            "INSERT INTO features (style, base_id, reference_id, codec_version, blob, notes,
                 cyclic, action, speed, direction_x, direction_z, primary_effector)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12)",
            params![
                style,
                base_id,
                reference_id,
                i64::from(codec::FORMAT_VERSION),
                codec::encode(features),
                notes,
                d.cyclic,
                d.action,
                d.speed,
                d.direction[0],
                d.direction[1],
                d.primary_effector.map(|e| e as i64),
            ],
        )
        .map_err(sql("inserting the feature set"))?;
        let id = tx.last_insert_rowid();
        tx.commit().map_err(sql("committing the add"))?;
        Ok(Added { id, existed: false })
    }

    fn rows(
        &self,
        filter: &str,
        args: &[&dyn rusqlite::ToSql],
    ) -> Result<Vec<FeatureRow>, StoreError> {
        let query = format!(
            "SELECT f.id, f.style, b.name, r.name, f.codec_version, f.created_at, f.notes, f.tags,
                    f.cyclic, f.action, f.speed, f.direction_x, f.direction_z,
                    f.primary_effector, length(f.blob)
             FROM features f JOIN motions b ON b.id = f.base_id JOIN motions r ON r.id = f.reference_id
             {filter} ORDER BY f.style, f.id"
        );
        let mut stmt = self
            .conn
            .prepare(&query)
            .map_err(sql("listing feature sets"))?;
        let rows = stmt
            .query_map(args, |r| {
                Ok(FeatureRow {
                    id: r.get(0)?,
                    style: r.get(1)?,
                    base: r.get(2)?,
                    reference: r.get(3)?,
                    codec_version: r.get(4)?,
                    created_at: r.get(5)?,
                    notes: r.get(6)?,
                    tags: r.get(7)?,
                    cyclic: r.get(8)?,
                    action: r.get(9)?,
                    speed: r.get(10)?,
                    direction: [r.get(11)?, r.get(12)?],
                    primary_effector: r.get::<_, Option<i64>>(13)?.map(|e| e as usize),
                    bytes: r.get(14)?,
                })
            })
            .map_err(sql("listing feature sets"))?;
        rows.collect::<Result<_, _>>()
            .map_err(sql("reading a feature row"))
    }

    /// Stored feature sets, of one style or all.
    ///
    /// # Errors
    /// SQLite errors.
    pub fn list(&self, style: Option<&str>) -> Result<Vec<FeatureRow>, StoreError> {
        match style {
            Some(s) => self.rows("WHERE f.style = ?1", &[&s]),
            None => self.rows("", &[]),
        }
    }

    /// One feature set's row.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] for an unknown id.
    pub fn row(&self, id: i64) -> Result<FeatureRow, StoreError> {
        self.rows("WHERE f.id = ?1", &[&id])?
            .pop()
            .ok_or(StoreError::NotFound(id))
    }

    /// Decodes one feature set.
    ///
    /// # Errors
    /// [`StoreError::NotFound`], or [`StoreError::Codec`] for a blob that does not decode.
    pub fn features(&self, id: i64) -> Result<StyleFeatures, StoreError> {
        let blob: Vec<u8> = self
            .conn
            .query_row("SELECT blob FROM features WHERE id = ?1", [id], |r| {
                r.get(0)
            })
            .optional()
            .map_err(sql("reading a feature blob"))?
            .ok_or(StoreError::NotFound(id))?;
        codec::decode(&blob).map_err(|source| StoreError::Codec { id, cause: source })
    }

    /// Removes a feature set, and its motions when nothing else uses them.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] for an unknown id.
    pub fn remove(&mut self, id: i64) -> Result<(), StoreError> {
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(sql("starting the remove transaction"))?;
        let n = tx
            .execute("DELETE FROM features WHERE id = ?1", [id])
            .map_err(sql("removing the feature set"))?;
        if n == 0 {
            return Err(StoreError::NotFound(id));
        }
        tx.execute(
            "DELETE FROM motions WHERE id NOT IN (SELECT base_id FROM features)
               AND id NOT IN (SELECT reference_id FROM features)",
            [],
        )
        .map_err(sql("removing unused motions"))?;
        tx.commit().map_err(sql("committing the remove"))
    }

    /// Every style with its number of feature sets.
    ///
    /// # Errors
    /// SQLite errors.
    pub fn styles(&self) -> Result<Vec<(String, usize)>, StoreError> {
        let mut stmt = self
            .conn
            .prepare("SELECT style, count(*) FROM features GROUP BY style ORDER BY style")
            .map_err(sql("listing styles"))?;
        let rows = stmt
            .query_map([], |r| Ok((r.get(0)?, r.get::<_, i64>(1)? as usize)))
            .map_err(sql("listing styles"))?;
        rows.collect::<Result<_, _>>()
            .map_err(sql("reading styles"))
    }

    /// The stored feature sets of `style` nearest `input`, best first, at most `top`.
    ///
    /// # Errors
    /// [`StoreError::NoStyle`] (listing the styles there are) when none has that style.
    pub fn rank(
        &self,
        style: &str,
        input: &Descriptors,
        top: usize,
    ) -> Result<Vec<Ranked>, StoreError> {
        let mut stmt = self
            .conn
            .prepare_cached(
                "SELECT id, cyclic, primary_effector, speed, direction_x, direction_z, action
                 FROM features WHERE style = ?1",
            )
            .map_err(sql("ranking feature sets"))?;
        let mut ranked: Vec<Ranked> = stmt
            .query_map([style], |r| {
                let descriptors = Descriptors {
                    cyclic: r.get(1)?,
                    primary_effector: r.get::<_, Option<i64>>(2)?.map(|e| e as usize),
                    activity: [0.0; 5],
                    speed: r.get(3)?,
                    direction: [r.get(4)?, r.get(5)?],
                    action: r.get(6)?,
                };
                Ok(Ranked {
                    id: r.get(0)?,
                    distance: distance(input, &descriptors),
                    descriptors,
                    base: String::new(),
                })
            })
            .map_err(sql("ranking feature sets"))?
            .collect::<Result<_, _>>()
            .map_err(sql("reading a candidate"))?;
        if ranked.is_empty() {
            let available = self.styles()?;
            let available = if available.is_empty() {
                "no styles yet".to_string()
            } else {
                available
                    .iter()
                    .map(|(s, n)| format!("{s} ({n})"))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            return Err(StoreError::NoStyle {
                style: style.to_string(),
                available,
            });
        }
        ranked.sort_by(|a, b| a.distance.total_cmp(&b.distance).then(a.id.cmp(&b.id)));
        ranked.truncate(top.max(1));
        for r in &mut ranked {
            r.base = self
                .conn
                .query_row(
                    "SELECT m.name FROM features f JOIN motions m ON m.id = f.base_id WHERE f.id = ?1",
                    [r.id],
                    |row| row.get(0),
                )
                .map_err(sql("naming a candidate's base motion"))?;
        }
        Ok(ranked)
    }

    /// Checks the database's integrity and that every blob decodes.
    ///
    /// # Errors
    /// SQLite errors (a database too damaged to read at all).
    pub fn check(&self) -> Result<CheckReport, StoreError> {
        let mut report = CheckReport {
            schema_version: self.schema_version()?,
            ..CheckReport::default()
        };
        let mut stmt = self
            .conn
            .prepare("PRAGMA integrity_check")
            .map_err(sql("checking integrity"))?;
        report.integrity = stmt
            .query_map([], |r| r.get(0))
            .map_err(sql("checking integrity"))?
            .collect::<Result<_, _>>()
            .map_err(sql("checking integrity"))?;
        let mut stmt = self
            .conn
            .prepare("PRAGMA foreign_key_check")
            .map_err(sql("checking foreign keys"))?;
        report.foreign_key_violations = stmt
            .query_map([], |_| Ok(()))
            .map_err(sql("checking foreign keys"))?
            .count();
        let mut stmt = self
            .conn
            .prepare("SELECT id, blob FROM features ORDER BY id")
            .map_err(sql("reading blobs"))?;
        let mut rows = stmt.query([]).map_err(sql("reading blobs"))?;
        while let Some(row) = rows.next().map_err(sql("reading blobs"))? {
            report.features += 1;
            let id: i64 = row.get(0).map_err(sql("reading blobs"))?;
            let blob: Vec<u8> = row.get(1).map_err(sql("reading blobs"))?;
            if let Err(e) = codec::decode(&blob) {
                report.bad_blobs.push((id, e.to_string()));
            }
        }
        Ok(report)
    }

    /// Writes a consistent copy of the whole library to `path` (a portable bundle: an
    /// ordinary styledb database).
    ///
    /// # Errors
    /// SQLite errors, for example when `path` exists.
    pub fn export(&self, path: impl AsRef<Path>) -> Result<(), StoreError> {
        let target = path.as_ref().display().to_string();
        self.conn
            .execute("VACUUM INTO ?1", [&target])
            .map_err(sql(&format!("exporting to {target}")))?;
        Ok(())
    }

    /// Adds every feature set of the bundle at `path` that this library lacks (matched by
    /// style and the content of its motions), in one transaction. Returns how many were new
    /// and how many were already there.
    ///
    /// # Errors
    /// [`StoreError::TooNew`] for a bundle from a newer styledb; SQLite errors.
    pub fn import(&mut self, path: impl AsRef<Path>) -> Result<(usize, usize), StoreError> {
        let name = path.as_ref().display().to_string();
        // Read-only: importing must not change the bundle (no WAL switch, no migration).
        let conn =
            Connection::open_with_flags(path.as_ref(), rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY)
                .map_err(sql(&format!("opening the bundle {name}")))?;
        let (found, known) = schema_versions(&conn, &name)?;
        if found < known {
            return Err(StoreError::OldBundle {
                path: name,
                found,
                known,
            });
        }
        let bundle = Store { conn, path: name };
        let motions: Vec<(i64, MotionColumns)> = {
            let mut stmt = bundle
                .conn
                .prepare(
                    "SELECT id, content_hash, name, source_path, skeleton_signature, frames,
                            frame_rate, keytimes, cyclic, action, speed, direction_x, direction_z,
                            primary_effector, activity FROM motions",
                )
                .map_err(sql("reading the bundle's motions"))?;
            stmt.query_map([], |r| Ok((r.get(0)?, MotionColumns::read(r)?)))
                .map_err(sql("reading the bundle's motions"))?
                .collect::<Result<_, _>>()
                .map_err(sql("reading the bundle's motions"))?
        };
        type BundleFeature = (
            String,
            i64,
            i64,
            i64,
            Vec<u8>,
            Option<String>,
            Option<String>,
            String,
        );
        let features: Vec<BundleFeature> = {
            let mut stmt = bundle
                .conn
                .prepare(
                    "SELECT style, base_id, reference_id, codec_version, blob, notes, tags, created_at
                     FROM features",
                )
                .map_err(sql("reading the bundle's features"))?;
            stmt.query_map([], |r| {
                Ok((
                    r.get(0)?,
                    r.get(1)?,
                    r.get(2)?,
                    r.get(3)?,
                    r.get(4)?,
                    r.get(5)?,
                    r.get(6)?,
                    r.get(7)?,
                ))
            })
            .map_err(sql("reading the bundle's features"))?
            .collect::<Result<_, _>>()
            .map_err(sql("reading the bundle's features"))?
        };
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(sql("starting the import transaction"))?;
        let mut ids = std::collections::HashMap::new();
        for (old, m) in &motions {
            ids.insert(*old, m.upsert(&tx)?);
        }
        let (mut new, mut old) = (0, 0);
        for (style, base, reference, version, blob, notes, tags, created) in features {
            let (Some(&b), Some(&r)) = (ids.get(&base), ids.get(&reference)) else {
                continue;
            };
            let (cyclic, action, speed, dx, dz, effector): (bool, Option<String>, f64, f64, f64, Option<i64>) = tx
                .query_row(
                    "SELECT cyclic, action, speed, direction_x, direction_z, primary_effector FROM motions WHERE id = ?1",
                    [b],
                    |row| Ok((row.get(0)?, row.get(1)?, row.get(2)?, row.get(3)?, row.get(4)?, row.get(5)?)),
                )
                .map_err(sql("reading an imported motion"))?;
            let n = tx
                .execute(
                    "INSERT OR IGNORE INTO features (style, base_id, reference_id, codec_version, blob,
                         notes, tags, created_at, cyclic, action, speed, direction_x, direction_z,
                         primary_effector)
                     VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)",
                    params![style, b, r, version, blob, notes, tags, created, cyclic, action, speed, dx, dz, effector],
                )
                .map_err(sql("importing a feature set"))?;
            if n == 1 {
                new += 1;
            } else {
                old += 1;
            }
        }
        tx.commit().map_err(sql("committing the import"))?;
        Ok((new, old))
    }

    /// The underlying connection, for tests and tools.
    pub fn connection(&self) -> &Connection {
        &self.conn
    }
}

/// A motion row's columns, for copying between databases.
struct MotionColumns {
    values: Vec<rusqlite::types::Value>,
}

impl MotionColumns {
    fn read(r: &rusqlite::Row) -> rusqlite::Result<MotionColumns> {
        Ok(MotionColumns {
            values: (1..15).map(|k| r.get(k)).collect::<rusqlite::Result<_>>()?,
        })
    }

    fn upsert(&self, tx: &rusqlite::Transaction) -> Result<i64, StoreError> {
        tx.execute(
            INSERT_MOTION,
            rusqlite::params_from_iter(self.values.iter()),
        )
        .map_err(sql("importing a motion"))?;
        tx.query_row(FIND_MOTION, [&self.values[0]], |r| r.get(0))
            .map_err(sql("finding an imported motion"))
    }
}

fn upsert_motion(tx: &rusqlite::Transaction, m: &MotionRecord) -> Result<i64, StoreError> {
    let d = &m.descriptors;
    tx.execute(
        INSERT_MOTION,
        params![
            m.content_hash,
            m.name,
            m.source_path,
            m.skeleton_signature,
            m.frames as i64,
            m.frame_rate,
            serde_json::to_string(&m.keytimes).expect("numbers serialise"),
            d.cyclic,
            d.action,
            d.speed,
            d.direction[0],
            d.direction[1],
            d.primary_effector.map(|e| e as i64),
            serde_json::to_string(&d.activity).expect("numbers serialise"),
        ],
    )
    .map_err(sql("recording a motion"))?;
    tx.query_row(FIND_MOTION, [&m.content_hash], |r| r.get(0))
        .map_err(sql("finding a recorded motion"))
}

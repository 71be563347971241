//! The style library: SQLite, with the schema in `migrations/` (embedded, applied by
//! rusqlite_migration), WAL, foreign keys and a busy timeout on every connection.
//!
//! Every write is one transaction (taken `IMMEDIATE`, so two processes adding at once queue
//! rather than fail), so a process killed in the middle leaves what it had committed and
//! nothing half-written. Queries rank on descriptor columns held beside each feature set and
//! decode only the blob of the feature set they return.
//!
//! Every row carries a SHA-256 of its content (schema 2), checked by [`Store::check`] and by
//! every read of a feature set; every blob carries its own (feature format 2). Reading
//! commands open the library read-only ([`Store::open_read_only`]), so that they work on a
//! read-only mount. A bundle being imported is never trusted: its schema must be exactly
//! this build's (no views, no triggers), its blobs are capped, and every row is decoded and
//! validated before the import commits.

use std::path::Path;

use include_dir::{Dir, include_dir};
use rusqlite::{Connection, OptionalExtension, TransactionBehavior, params};
use rusqlite_migration::Migrations;
use serde::Serialize;
use sha2::{Digest, Sha256};

use crate::body::keytimes::EFFECTOR_NAMES;
use crate::library::descriptors::{Descriptors, Terms, distance_terms};
use crate::library::validate;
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
    #[error("{operation}: {}", short(cause))]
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
    #[error("no feature sets of style '{style}'{suggestion}; the library has: {available}")]
    NoStyle {
        style: String,
        /// `, did you mean 'x'?` or nothing.
        suggestion: String,
        /// At most [`NO_STYLE_LISTED`] styles with their counts, then how many more.
        available: String,
    },
    /// Something that would have been stored is not usable; `what` names it (a file, a
    /// bundle row), `why` says which field or number.
    #[error("{what}: {why}")]
    Invalid { what: String, why: String },
    #[error(
        "{} {id} is corrupt: its row changed after it was written (the checksum does not match)",
        if *table == "motions" { "motion" } else { "feature" }
    )]
    Checksum { table: &'static str, id: i64 },
    #[error(
        "{path} is not a styledb library: it has schema version 0 and already holds a table called {table}"
    )]
    Foreign { path: String, table: String },
    #[error("no library at {path}, so no styles yet")]
    Missing { path: String },
    #[error(
        "{path} has schema version {found}, older than this styledb's {known}, and cannot be upgraded where it is (it is read-only)"
    )]
    OldLibrary {
        path: String,
        found: i64,
        known: i64,
    },
    #[error("the bundle {path} is not a plain styledb library: {why}")]
    BadBundle { path: String, why: String },
    #[error("{operation}: {cause}")]
    Io {
        operation: String,
        cause: std::io::Error,
    },
    #[error("{path} exists; choose a new file name")]
    Exists { path: String },
}

/// At most this many styles are listed when a query names one the library lacks: a
/// screenful, whatever the size of the library.
pub const NO_STYLE_LISTED: usize = 20;

/// The largest feature blob an import reads; a real one is tens of kilobytes.
pub const MAX_BLOB_BYTES: i64 = codec::MAX_FILE_BYTES as i64;

/// How often [`Store::open`] retries after losing a race with another process.
const OPEN_RETRIES: usize = 20;

impl StoreError {
    /// Whether the error comes from another process holding the database at that moment.
    /// "Already exists" from a migration, and a table in the way at schema version 0
    /// ([`foreign_table`]), are a race lost to another styledb creating the same library
    /// only if that one has recorded its schema version since: the version was read as 0
    /// just before it committed its first migration, and its tables met just after. A table
    /// of another program leaves the version at 0.
    fn is_contention(&self, path: &Path) -> bool {
        let recorded = || {
            Connection::open_with_flags(path, rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY)
                .and_then(|c| c.pragma_query_value(None, "user_version", |r| r.get::<_, i64>(0)))
                .is_ok_and(|v| v > 0)
        };
        let text = match self {
            StoreError::Sqlite { cause, .. } => cause.to_string(),
            StoreError::Migration { cause, .. } => cause.to_string(),
            StoreError::Foreign { .. } => return recorded(),
            _ => return false,
        };
        if text.contains("locked") || text.contains("busy") {
            return true;
        }
        text.contains("already exists") && recorded()
    }
}

/// The first line of a migration error, at most 300 bytes: rusqlite_migration's message
/// holds the whole migration's SQL, which is no help to a user.
fn short(cause: &impl std::fmt::Display) -> String {
    let text = cause.to_string();
    let line = text.lines().next().unwrap_or_default();
    let mut end = line.len().min(300);
    while !line.is_char_boundary(end) {
        end -= 1;
    }
    if end < text.len() {
        format!("{}…", &line[..end])
    } else {
        line.to_string()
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

/// The schema version from which rows carry checksums.
const CHECKSUM_SCHEMA: i64 = 2;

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

/// Records a motion unless one with its content hash is there (`?1` is the hash). Only that
/// conflict is ignored: `OR IGNORE` would also swallow a NOT NULL failure (a NaN is stored as
/// NULL) and leave the caller to find no row.
const INSERT_MOTION: &str = "INSERT INTO motions (content_hash, name, source_path,
    skeleton_signature, frames, frame_rate, keytimes, cyclic, action, speed, direction_x,
    direction_z, primary_effector, activity)
    VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)
    ON CONFLICT (content_hash) DO NOTHING";

/// The columns a motion's checksum covers, in order.
const MOTION_CONTENT: &str = "content_hash, name, source_path, skeleton_signature, frames,
    frame_rate, keytimes, cyclic, action, speed, direction_x, direction_z, primary_effector,
    activity";

/// The columns a feature set's checksum covers (its motions by content, not by id, so that
/// the checksum survives an import into another library).
const FEATURE_CONTENT: &str = "f.style, b.content_hash, r.content_hash, f.codec_version, f.blob,
    f.notes, f.tags, f.created_at, f.cyclic, f.action, f.speed, f.direction_x, f.direction_z,
    f.primary_effector";

/// SHA-256 in hex over SQL values, each tagged with its type and (for text and blobs) its
/// length, so that no two different rows hash alike by running fields together.
fn row_checksum(values: &[rusqlite::types::ValueRef]) -> String {
    use rusqlite::types::ValueRef;
    let mut h = Sha256::new();
    for v in values {
        match v {
            ValueRef::Null => h.update([0]),
            ValueRef::Integer(i) => {
                h.update([1]);
                h.update(i.to_le_bytes());
            }
            ValueRef::Real(x) => {
                h.update([2]);
                h.update(x.to_bits().to_le_bytes());
            }
            ValueRef::Text(t) | ValueRef::Blob(t) => {
                h.update([if matches!(v, ValueRef::Text(_)) { 3 } else { 4 }]);
                h.update((t.len() as u64).to_le_bytes());
                h.update(t);
            }
        }
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// The checksum a motion row should have and the one it has.
fn motion_checksums(conn: &Connection, id: i64) -> Result<(String, Option<String>), StoreError> {
    conn.query_row(
        &format!("SELECT {MOTION_CONTENT}, checksum FROM motions WHERE id = ?1"),
        [id],
        |r| {
            let values = (0..14)
                .map(|k| r.get_ref(k))
                .collect::<Result<Vec<_>, _>>()?;
            Ok((row_checksum(&values), r.get(14)?))
        },
    )
    .map_err(sql("checksumming a motion"))
}

/// The checksum a feature row should have and the one it has.
fn feature_checksums(conn: &Connection, id: i64) -> Result<(String, Option<String>), StoreError> {
    conn.query_row(
        &format!(
            "SELECT {FEATURE_CONTENT}, f.checksum FROM features f
             JOIN motions b ON b.id = f.base_id JOIN motions r ON r.id = f.reference_id
             WHERE f.id = ?1"
        ),
        [id],
        |r| {
            let values = (0..14)
                .map(|k| r.get_ref(k))
                .collect::<Result<Vec<_>, _>>()?;
            Ok((row_checksum(&values), r.get(14)?))
        },
    )
    .optional()
    .map_err(sql("checksumming a feature set"))?
    .ok_or(StoreError::NotFound(id))
}

/// Writes the checksum of one row of `table` (`motions` or `features`).
fn set_checksum(tx: &Connection, table: &'static str, id: i64) -> Result<(), StoreError> {
    let (sum, _) = if table == "motions" {
        motion_checksums(tx, id)?
    } else {
        feature_checksums(tx, id)?
    };
    tx.execute(
        &format!("UPDATE {table} SET checksum = ?1 WHERE id = ?2"),
        params![sum, id],
    )
    .map_err(sql("writing a checksum"))?;
    Ok(())
}

/// Writes the checksum of every row of `table` (`motions` or `features`) that has none.
fn fill_checksums(tx: &rusqlite::Transaction, table: &'static str) -> Result<(), StoreError> {
    let ids: Vec<i64> = tx
        .prepare(&format!("SELECT id FROM {table} WHERE checksum IS NULL"))
        .and_then(|mut s| s.query_map([], |r| r.get(0))?.collect())
        .map_err(sql("finding rows without a checksum"))?;
    for id in ids {
        set_checksum(tx, table, id)?;
    }
    Ok(())
}

/// A table of another program's in a database with schema version 0 whose name the first
/// migration needs.
fn foreign_table(conn: &Connection) -> Result<Option<String>, StoreError> {
    conn.query_row(
        "SELECT name FROM sqlite_schema WHERE name IN ('motions', 'features',
             'features_by_style', 'features_by_base', 'features_by_reference') LIMIT 1",
        [],
        |r| r.get(0),
    )
    .optional()
    .map_err(sql("looking at the database's tables"))
}

/// `path` as an SQLite URI with `immutable=1`: for a library in a place where even the WAL
/// index cannot be created (a read-only mount). Percent-encodes what a URI path cannot hold.
fn immutable_uri(path: &Path) -> String {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut uri = String::from("file:");
    for b in absolute.as_os_str().as_encoded_bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => {
                uri.push(*b as char)
            }
            _ => uri.push_str(&format!("%{b:02X}")),
        }
    }
    uri.push_str("?immutable=1");
    uri
}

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
    /// The distance's terms ([`Terms::total`] is `distance`).
    pub terms: Terms,
    pub descriptors: Descriptors,
    pub base: String,
    /// When the set is offered for another effector than its own (its descriptors are then
    /// the remapped ones): see [`crate::library::choice::candidates`].
    pub remap: Option<crate::style::remap::Remapping>,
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
    /// Rows (`motions` or `features`, id) whose checksum is missing or does not match their
    /// content: changed after they were written.
    pub bad_checksums: Vec<(String, i64)>,
}

impl CheckReport {
    pub fn is_ok(&self) -> bool {
        self.integrity == ["ok"]
            && self.foreign_key_violations == 0
            && self.bad_blobs.is_empty()
            && self.bad_checksums.is_empty()
    }
}

/// An open style library.
pub struct Store {
    conn: Connection,
    path: String,
}

impl Store {
    /// Opens (creating if needed) and upgrades the library at `path`, for writing.
    ///
    /// # Errors
    /// [`StoreError::TooNew`] for a database written by a newer styledb,
    /// [`StoreError::Foreign`] for another program's database in the way; SQLite and
    /// migration errors naming the operation.
    pub fn open(path: impl AsRef<Path>) -> Result<Store, StoreError> {
        // Two processes creating one library race for its first migration and for the switch
        // to WAL; the loser sees "locked" or "already exists" and simply tries again.
        let mut attempt = 0;
        loop {
            match Store::open_once(path.as_ref()) {
                Err(e) if attempt < OPEN_RETRIES && e.is_contention(path.as_ref()) => {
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
        if found == 0
            && let Some(table) = foreign_table(&conn)?
        {
            return Err(StoreError::Foreign { path: name, table });
        }
        if found < known {
            migrations()
                .to_latest(&mut conn)
                .map_err(|source| StoreError::Migration {
                    operation: format!("upgrading {name} from schema {found} to {known}"),
                    cause: source,
                })?;
            if found < CHECKSUM_SCHEMA {
                let tx = conn
                    .transaction_with_behavior(TransactionBehavior::Immediate)
                    .map_err(sql("starting the checksum upgrade"))?;
                fill_checksums(&tx, "motions")?;
                fill_checksums(&tx, "features")?;
                tx.commit()
                    .map_err(sql("committing the checksum upgrade"))?;
            }
        }
        Ok(Store { conn, path: name })
    }

    /// Opens an existing library for reading only: nothing is created, switched or upgraded,
    /// so it works on a read-only mount or in a folder one cannot write.
    ///
    /// # Errors
    /// [`StoreError::Missing`] when there is no file, [`StoreError::TooNew`] /
    /// [`StoreError::OldLibrary`] for another schema version, SQLite errors.
    pub fn open_read_only(path: impl AsRef<Path>) -> Result<Store, StoreError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        if !path.exists() {
            return Err(StoreError::Missing { path: name });
        }
        let open = || -> Result<Connection, StoreError> {
            let conn =
                Connection::open_with_flags(path, rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY)
                    .map_err(sql(&format!("opening {name}")))?;
            conn.busy_timeout(std::time::Duration::from_millis(BUSY_TIMEOUT_MS.into()))
                .map_err(sql("setting the busy timeout"))?;
            // A WAL library needs its WAL index, which a reader may be unable to create.
            conn.pragma_query_value(None, "user_version", |r| r.get::<_, i64>(0))
                .map_err(sql(&format!("reading {name}")))?;
            Ok(conn)
        };
        let conn = match open() {
            Ok(conn) => conn,
            Err(first) => {
                // Where nothing can be written nobody else writes either: read the file as
                // it is, without the WAL index.
                let flags = rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY
                    | rusqlite::OpenFlags::SQLITE_OPEN_URI;
                let conn =
                    Connection::open_with_flags(immutable_uri(path), flags).map_err(|_| first)?;
                conn.pragma_query_value(None, "user_version", |r| r.get::<_, i64>(0))
                    .map_err(sql(&format!("reading {name}")))?;
                conn
            }
        };
        let (found, known) = schema_versions(&conn, &name)?;
        if found < known {
            return Err(StoreError::OldLibrary {
                path: name,
                found,
                known,
            });
        }
        Ok(Store { conn, path: name })
    }

    /// Opens an existing library for a command that only reads it: read-only
    /// ([`Store::open_read_only`]), except that a library of an older schema is upgraded
    /// first when it can be written (as any command did before reading commands opened
    /// read-only).
    ///
    /// # Errors
    /// As [`Store::open_read_only`]; [`StoreError::OldLibrary`] when an old library cannot be
    /// upgraded.
    pub fn open_to_read(path: impl AsRef<Path>) -> Result<Store, StoreError> {
        match Store::open_read_only(path.as_ref()) {
            Err(old @ StoreError::OldLibrary { .. }) => {
                Store::open(path.as_ref()).map_err(|_| old)?;
                Store::open_read_only(path)
            }
            other => other,
        }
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
    /// and reference (by content) a second time writes nothing and says so. Everything is
    /// validated first: the style name, both motion records and every number of the features.
    ///
    /// # Errors
    /// [`StoreError::Invalid`] naming the file (or the style) and the number or field that is
    /// wrong; SQLite errors naming the operation.
    pub fn add(
        &mut self,
        style: &str,
        base: &MotionRecord,
        reference: &MotionRecord,
        features: &StyleFeatures,
        notes: Option<&str>,
    ) -> Result<Added, StoreError> {
        let invalid = |what: &str| {
            let what = what.to_string();
            move |why| StoreError::Invalid { what, why }
        };
        validate::check_name("style", style).map_err(invalid("the style"))?;
        if let Some(n) = notes {
            validate::check_text("notes", n).map_err(invalid("the notes"))?;
        }
        for m in [base, reference] {
            validate::check_motion(m).map_err(invalid(&validate::printable(&m.name)))?;
        }
        codec::validate(features).map_err(invalid(&format!(
            "the features of {} → {}",
            validate::printable(&base.name),
            validate::printable(&reference.name)
        )))?;
        let blob = codec::encode(features);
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
                blob,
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
        set_checksum(&tx, "features", id)?;
        tx.commit().map_err(sql("committing the add"))?;
        Ok(Added { id, existed: false })
    }

    /// The id of the feature set of `style` from the motions with these content hashes, if
    /// the library holds it: lets a batch skip pairs it stored before without extracting.
    ///
    /// # Errors
    /// SQLite errors.
    pub fn find_pair(
        &self,
        style: &str,
        base_hash: &str,
        reference_hash: &str,
    ) -> Result<Option<i64>, StoreError> {
        self.conn
            .query_row(
                "SELECT f.id FROM features f JOIN motions b ON b.id = f.base_id
                 JOIN motions r ON r.id = f.reference_id
                 WHERE f.style = ?1 AND b.content_hash = ?2 AND r.content_hash = ?3",
                params![style, base_hash, reference_hash],
                |r| r.get(0),
            )
            .optional()
            .map_err(sql("looking for a stored pair"))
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

    /// Decodes one feature set, after checking its row's checksum.
    ///
    /// # Errors
    /// [`StoreError::NotFound`], [`StoreError::Checksum`] for a row that changed after it
    /// was written, or [`StoreError::Codec`] for a blob that does not decode.
    pub fn features(&self, id: i64) -> Result<StyleFeatures, StoreError> {
        let blob: Vec<u8> = self
            .conn
            .query_row("SELECT blob FROM features WHERE id = ?1", [id], |r| {
                r.get(0)
            })
            .optional()
            .map_err(sql("reading a feature blob"))?
            .ok_or(StoreError::NotFound(id))?;
        let features =
            codec::decode(&blob).map_err(|source| StoreError::Codec { id, cause: source })?;
        let (want, have) = feature_checksums(&self.conn, id)?;
        if have.is_some_and(|h| h != want) {
            return Err(StoreError::Checksum {
                table: "features",
                id,
            });
        }
        Ok(features)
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
                let terms = distance_terms(input, &descriptors);
                Ok(Ranked {
                    id: r.get(0)?,
                    distance: terms.total(),
                    terms,
                    descriptors,
                    base: String::new(),
                    remap: None,
                })
            })
            .map_err(sql("ranking feature sets"))?
            .collect::<Result<_, _>>()
            .map_err(sql("reading a candidate"))?;
        if ranked.is_empty() {
            return Err(self.no_style(style)?);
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

    /// The error for a style the library lacks: a suggestion and at most [`NO_STYLE_LISTED`]
    /// of the styles there are.
    fn no_style(&self, style: &str) -> Result<StoreError, StoreError> {
        let styles = self.styles()?;
        let nearest = styles
            .iter()
            .map(|(s, _)| (edit_distance(&style.to_lowercase(), &s.to_lowercase()), s))
            .min();
        let suggestion = match nearest {
            Some((d, s)) if d <= 2.max(style.chars().count() / 3) => {
                format!(", did you mean '{s}'?")
            }
            _ => String::new(),
        };
        let available = if styles.is_empty() {
            "no styles yet".to_string()
        } else {
            let mut text = styles
                .iter()
                .take(NO_STYLE_LISTED)
                .map(|(s, n)| format!("{s} ({n})"))
                .collect::<Vec<_>>()
                .join(", ");
            if styles.len() > NO_STYLE_LISTED {
                text.push_str(&format!(
                    " and {} more (see `styledb styles`)",
                    styles.len() - NO_STYLE_LISTED
                ));
            }
            text
        };
        Ok(StoreError::NoStyle {
            style: style.to_string(),
            suggestion,
            available,
        })
    }

    /// Checks the database's integrity, every row's checksum and that every blob decodes.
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
        for table in ["motions", "features"] {
            let ids: Vec<i64> = self
                .conn
                .prepare(&format!("SELECT id FROM {table} ORDER BY id"))
                .and_then(|mut s| s.query_map([], |r| r.get(0))?.collect())
                .map_err(sql("reading row ids"))?;
            for id in ids {
                let (want, have) = if table == "motions" {
                    motion_checksums(&self.conn, id)?
                } else {
                    feature_checksums(&self.conn, id)?
                };
                if have.as_deref() != Some(want.as_str()) {
                    report.bad_checksums.push((table.to_string(), id));
                }
            }
        }
        Ok(report)
    }

    /// Writes a consistent copy of the whole library to `path` (a portable bundle: an
    /// ordinary styledb database). The copy is made beside it under a temporary name and
    /// moved into place only when complete, so a failed export leaves no file behind.
    ///
    /// # Errors
    /// [`StoreError::Exists`] when `path` exists; SQLite errors.
    pub fn export(&self, path: impl AsRef<Path>) -> Result<(), StoreError> {
        let path = path.as_ref();
        let target = path.display().to_string();
        if path.exists() {
            return Err(StoreError::Exists { path: target });
        }
        let file_name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "bundle".into());
        let temporary = path.with_file_name(format!(".{file_name}.partial-{}", std::process::id()));
        let _ = std::fs::remove_file(&temporary);
        let io = |cause: std::io::Error| StoreError::Io {
            operation: format!("moving the export into place at {target}"),
            cause,
        };
        let result = self
            .conn
            .execute("VACUUM INTO ?1", [temporary.display().to_string()])
            .map_err(sql(&format!("exporting to {target}")))
            .and_then(|_| {
                // A hard link does not replace a file that appeared meanwhile; rename would.
                match std::fs::hard_link(&temporary, path) {
                    Ok(()) => Ok(()),
                    Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                        Err(StoreError::Exists {
                            path: target.clone(),
                        })
                    }
                    Err(_) if !path.exists() => std::fs::rename(&temporary, path).map_err(io),
                    Err(e) => Err(io(e)),
                }
            });
        let _ = std::fs::remove_file(&temporary);
        result
    }

    /// Adds every feature set of the bundle at `path` that this library lacks (matched by
    /// style and the content of its motions), in one transaction. Returns how many were new
    /// and how many were already there.
    ///
    /// The bundle is untrusted. It is opened read-only; its schema must be exactly the one
    /// this build creates (so no views, triggers or generated columns run: only the two
    /// tables are read, with their columns named); blobs over [`MAX_BLOB_BYTES`] are not
    /// read; and every row is checked — checksums, names, numbers, references, and each
    /// blob decoded — before anything is committed. One bad row refuses the whole bundle.
    ///
    /// # Errors
    /// [`StoreError::TooNew`] / [`StoreError::OldBundle`] for another schema version,
    /// [`StoreError::BadBundle`] saying what is wrong with it; SQLite errors.
    pub fn import(&mut self, path: impl AsRef<Path>) -> Result<(usize, usize), StoreError> {
        let name = path.as_ref().display().to_string();
        let bad = |why: String| StoreError::BadBundle {
            path: name.clone(),
            why,
        };
        if !path.as_ref().is_file() {
            return Err(bad("not a regular file".into()));
        }
        let flags =
            rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY | rusqlite::OpenFlags::SQLITE_OPEN_NO_MUTEX;
        let conn = Connection::open_with_flags(path.as_ref(), flags)
            .map_err(sql(&format!("opening the bundle {name}")))?;
        // Belt and braces: the schema check below is what keeps the bundle's SQL from
        // running, these keep anything it might still name from writing or calling out.
        conn.pragma_update(None, "query_only", "ON")
            .map_err(sql("making the bundle read-only"))?;
        conn.pragma_update(None, "trusted_schema", "OFF")
            .map_err(sql("distrusting the bundle's schema"))?;
        let (found, known) = schema_versions(&conn, &name)?;
        if found < known {
            return Err(StoreError::OldBundle {
                path: name,
                found,
                known,
            });
        }
        let theirs = schema_of(&conn).map_err(sql("reading the bundle's schema"))?;
        if theirs != expected_schema()? {
            let ours = expected_schema()?;
            // A view or trigger first: that is what would have run.
            let mut extras: Vec<_> = theirs.iter().filter(|e| !ours.contains(e)).collect();
            extras.sort_by_key(|(kind, _, _)| !matches!(kind.as_str(), "view" | "trigger"));
            let extra = extras
                .first()
                .map(|(kind, n, _)| {
                    format!(
                        "it has the {kind} '{}', which this styledb does not make",
                        validate::printable(n)
                    )
                })
                .unwrap_or_else(|| "it lacks part of the styledb schema".into());
            return Err(bad(extra));
        }

        // The motions: few and small, so read and checked whole first.
        let mut motions: std::collections::HashMap<i64, Vec<rusqlite::types::Value>> =
            std::collections::HashMap::new();
        {
            let mut stmt = conn
                .prepare(&format!(
                    "SELECT id, {MOTION_CONTENT}, checksum FROM main.motions"
                ))
                .map_err(sql("reading the bundle's motions"))?;
            let mut rows = stmt
                .query([])
                .map_err(sql("reading the bundle's motions"))?;
            while let Some(r) = rows.next().map_err(sql("reading the bundle's motions"))? {
                let id: i64 = r.get(0).map_err(sql("reading a bundle motion"))?;
                let what = |why: String| bad(format!("motion {id}: {why}"));
                let values: Vec<rusqlite::types::ValueRef> = (1..15)
                    .map(|k| r.get_ref(k))
                    .collect::<Result<_, _>>()
                    .map_err(sql("reading a bundle motion"))?;
                let checksum: Option<String> = r.get(15).map_err(sql("reading a bundle motion"))?;
                if checksum.as_deref() != Some(row_checksum(&values).as_str()) {
                    return Err(what("its checksum is missing or does not match".into()));
                }
                let record = motion_record(&values).map_err(what)?;
                validate::check_motion(&record).map_err(what)?;
                let owned = values
                    .iter()
                    .map(|v| rusqlite::types::Value::try_from(*v))
                    .collect::<Result<_, _>>()
                    .map_err(|e| what(e.to_string()))?;
                motions.insert(id, owned);
            }
        }

        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(sql("starting the import transaction"))?;
        let mut ids = std::collections::HashMap::new();
        let (mut new, mut old) = (0, 0);
        let mut stmt = conn
            .prepare(&format!(
                "SELECT f.id, f.base_id, f.reference_id, length(f.blob),
                        CASE WHEN length(f.blob) <= {MAX_BLOB_BYTES} THEN f.blob END,
                        f.style, f.codec_version, f.notes, f.tags, f.created_at, f.checksum
                 FROM main.features f ORDER BY f.id"
            ))
            .map_err(sql("reading the bundle's features"))?;
        let mut rows = stmt
            .query([])
            .map_err(sql("reading the bundle's features"))?;
        while let Some(r) = rows.next().map_err(sql("reading the bundle's features"))? {
            let id: i64 = r.get(0).map_err(sql("reading a bundle feature set"))?;
            let what = |why: String| bad(format!("feature set {id}: {why}"));
            let (base, reference): (i64, i64) = (
                r.get(1).map_err(sql("reading a bundle feature set"))?,
                r.get(2).map_err(sql("reading a bundle feature set"))?,
            );
            let length: i64 = r.get(3).map_err(sql("reading a bundle feature set"))?;
            if length > MAX_BLOB_BYTES {
                return Err(what(format!(
                    "its blob has {length} bytes, more than the {MAX_BLOB_BYTES} a feature set may have"
                )));
            }
            let blob: Vec<u8> = r.get(4).map_err(sql("reading a bundle feature set"))?;
            let style: String = r.get(5).map_err(sql("reading a bundle feature set"))?;
            let version: i64 = r.get(6).map_err(sql("reading a bundle feature set"))?;
            let notes: Option<String> = r.get(7).map_err(sql("reading a bundle feature set"))?;
            let tags: Option<String> = r.get(8).map_err(sql("reading a bundle feature set"))?;
            let created: String = r.get(9).map_err(sql("reading a bundle feature set"))?;
            let checksum: Option<String> =
                r.get(10).map_err(sql("reading a bundle feature set"))?;
            let (Some(b), Some(m)) = (motions.get(&base), motions.get(&reference)) else {
                return Err(what(format!(
                    "it refers to motion {} which the bundle lacks",
                    if motions.contains_key(&base) {
                        reference
                    } else {
                        base
                    }
                )));
            };
            validate::check_name("style", &style).map_err(what)?;
            for (field, text) in [("notes", &notes), ("tags", &tags)] {
                if let Some(t) = text {
                    validate::check_text(field, t).map_err(what)?;
                }
            }
            validate::check_text("creation time", &created).map_err(what)?;
            codec::decode(&blob).map_err(|e| what(e.to_string()))?;
            if Some(&version) != blob.get(MAGIC_LEN).map(|&v| i64::from(v)).as_ref() {
                return Err(what(format!(
                    "codec version {version} but the blob is version {}",
                    blob[MAGIC_LEN]
                )));
            }
            let (want, _) = feature_checksums(&conn, id)?;
            if checksum.as_deref() != Some(want.as_str()) {
                return Err(what("its checksum is missing or does not match".into()));
            }
            // Descriptors travel with the base motion: copied from it, as `add` does.
            let base_id = match ids.get(&base) {
                Some(&i) => i,
                None => {
                    let i = upsert_values(&tx, b)?;
                    ids.insert(base, i);
                    i
                }
            };
            let reference_id = match ids.get(&reference) {
                Some(&i) => i,
                None => {
                    let i = upsert_values(&tx, m)?;
                    ids.insert(reference, i);
                    i
                }
            };
            let n = tx
                .execute(
                    "INSERT INTO features (style, base_id, reference_id, codec_version, blob,
                         notes, tags, created_at, cyclic, action, speed, direction_x, direction_z,
                         primary_effector)
                     SELECT ?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, cyclic, action, speed, direction_x,
                            direction_z, primary_effector FROM motions WHERE id = ?2
                     ON CONFLICT (style, base_id, reference_id) DO NOTHING",
                    params![
                        style,
                        base_id,
                        reference_id,
                        version,
                        blob,
                        notes,
                        tags,
                        created
                    ],
                )
                .map_err(sql("importing a feature set"))?;
            if n == 1 {
                set_checksum(&tx, "features", tx.last_insert_rowid())?;
                new += 1;
            } else {
                old += 1;
            }
        }
        drop(rows);
        drop(stmt);
        tx.commit().map_err(sql("committing the import"))?;
        Ok((new, old))
    }

    /// The underlying connection, for tests and tools.
    pub fn connection(&self) -> &Connection {
        &self.conn
    }
}

/// The bytes before a blob's format-version byte.
const MAGIC_LEN: usize = codec::MAGIC.len();

/// The schema of the database on `conn`: every entry of `sqlite_schema`, sorted.
fn schema_of(conn: &Connection) -> rusqlite::Result<Vec<(String, String, Option<String>)>> {
    let mut stmt =
        conn.prepare("SELECT type, name, sql FROM main.sqlite_schema ORDER BY type, name")?;
    stmt.query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))?
        .collect()
}

/// The schema this build creates, from the embedded migrations run on an empty database.
fn expected_schema() -> Result<Vec<(String, String, Option<String>)>, StoreError> {
    let mut conn = Connection::open_in_memory().map_err(sql("opening a scratch database"))?;
    migrations()
        .to_latest(&mut conn)
        .map_err(|cause| StoreError::Migration {
            operation: "creating a scratch library".into(),
            cause,
        })?;
    schema_of(&conn).map_err(sql("reading the scratch schema"))
}

/// A motion record from its columns in [`MOTION_CONTENT`] order, for validation.
fn motion_record(values: &[rusqlite::types::ValueRef]) -> Result<MotionRecord, String> {
    use rusqlite::types::ValueRef;
    let text = |k: usize| -> Result<Option<String>, String> {
        match values[k] {
            ValueRef::Null => Ok(None),
            ValueRef::Text(t) => std::str::from_utf8(t)
                .map(|t| Some(t.to_string()))
                .map_err(|_| format!("column {k} is not UTF-8")),
            _ => Err(format!("column {k} is not text")),
        }
    };
    let need = |k: usize| text(k)?.ok_or_else(|| format!("column {k} is empty"));
    let real = |k: usize| match values[k] {
        ValueRef::Real(x) => Ok(x),
        ValueRef::Integer(i) => Ok(i as f64),
        _ => Err(format!("column {k} is not a number")),
    };
    let int = |k: usize| match values[k] {
        ValueRef::Integer(i) => Ok(Some(i)),
        ValueRef::Null => Ok(None),
        _ => Err(format!("column {k} is not an integer")),
    };
    let count = |k: usize| -> Result<usize, String> {
        int(k)?
            .and_then(|i| usize::try_from(i).ok())
            .ok_or_else(|| format!("column {k} is not a count"))
    };
    let keytimes: Vec<usize> = serde_json::from_str(&need(6)?)
        .map_err(|e| format!("the keytimes are not a list of frames: {e}"))?;
    let activity: [f64; 5] = serde_json::from_str(&need(13)?)
        .map_err(|e| format!("the activity is not five numbers: {e}"))?;
    let effector = match int(12)? {
        None => None,
        Some(e) => Some(
            usize::try_from(e)
                .ok()
                .filter(|&e| e < EFFECTOR_NAMES.len())
                .ok_or_else(|| format!("primary effector {e} does not exist"))?,
        ),
    };
    Ok(MotionRecord {
        content_hash: need(0)?,
        name: need(1)?,
        source_path: text(2)?,
        skeleton_signature: need(3)?,
        frames: count(4)?,
        frame_rate: real(5)?,
        keytimes,
        descriptors: Descriptors {
            cyclic: int(7)?.is_some_and(|c| c != 0),
            primary_effector: effector,
            activity,
            direction: [real(10)?, real(11)?],
            speed: real(9)?,
            action: text(8)?,
        },
    })
}

/// Records a motion from its columns in [`MOTION_CONTENT`] order unless one with its content
/// hash is there; returns its id here.
fn upsert_values(
    tx: &rusqlite::Transaction,
    values: &[rusqlite::types::Value],
) -> Result<i64, StoreError> {
    let inserted = tx
        .execute(INSERT_MOTION, rusqlite::params_from_iter(values.iter()))
        .map_err(sql("importing a motion"))?;
    let id = tx
        .query_row(FIND_MOTION, [&values[0]], |r| r.get(0))
        .map_err(sql("finding an imported motion"))?;
    if inserted == 1 {
        set_checksum(tx, "motions", id)?;
    }
    Ok(id)
}

/// Levenshtein distance over characters, for "did you mean".
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (above + 1)
                .min(row[j] + 1)
                .min(diagonal + usize::from(ca != cb));
            diagonal = above;
        }
    }
    row[b.len()]
}

fn upsert_motion(tx: &rusqlite::Transaction, m: &MotionRecord) -> Result<i64, StoreError> {
    let d = &m.descriptors;
    let inserted = tx
        .execute(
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
    let id = tx
        .query_row(FIND_MOTION, [&m.content_hash], |r| r.get(0))
        .map_err(sql("finding a recorded motion"))?;
    if inserted == 1 {
        set_checksum(tx, "motions", id)?;
    }
    Ok(id)
}

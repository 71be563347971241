-- Motions that style features were extracted from, with the descriptors that queries rank by.
CREATE TABLE motions (
    id INTEGER PRIMARY KEY,
    content_hash TEXT NOT NULL UNIQUE,
    name TEXT NOT NULL,
    source_path TEXT,
    skeleton_signature TEXT NOT NULL,
    frames INTEGER NOT NULL,
    frame_rate REAL NOT NULL,
    keytimes TEXT NOT NULL,
    cyclic INTEGER NOT NULL,
    action TEXT,
    speed REAL NOT NULL,
    direction_x REAL NOT NULL,
    direction_z REAL NOT NULL,
    primary_effector INTEGER,
    activity TEXT NOT NULL
) STRICT;

-- One row per extracted base/reference pair. The base motion's descriptors are copied in so
-- that ranking reads one covering index and decodes only the winner's blob.
CREATE TABLE features (
    id INTEGER PRIMARY KEY,
    style TEXT NOT NULL,
    base_id INTEGER NOT NULL REFERENCES motions(id) ON DELETE RESTRICT,
    reference_id INTEGER NOT NULL REFERENCES motions(id) ON DELETE RESTRICT,
    codec_version INTEGER NOT NULL,
    blob BLOB NOT NULL,
    created_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')),
    notes TEXT,
    tags TEXT,
    cyclic INTEGER NOT NULL,
    action TEXT,
    speed REAL NOT NULL,
    direction_x REAL NOT NULL,
    direction_z REAL NOT NULL,
    primary_effector INTEGER,
    UNIQUE (style, base_id, reference_id)
) STRICT;

CREATE INDEX features_by_style ON features (
    style, cyclic, primary_effector, speed, direction_x, direction_z, action, id
);
CREATE INDEX features_by_base ON features (base_id);
CREATE INDEX features_by_reference ON features (reference_id);

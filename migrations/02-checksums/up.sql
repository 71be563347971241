-- A SHA-256 over each row's content (see `row_checksum` in src/library/store.rs), so that
-- `styledb check` and every read of a feature set notice bytes that changed after they were
-- written: SQLite's integrity check only sees damaged pages, not changed values. Rows of
-- older libraries get theirs when the library is upgraded.
ALTER TABLE motions ADD COLUMN checksum TEXT;
ALTER TABLE features ADD COLUMN checksum TEXT;

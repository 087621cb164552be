-- grainpress database schema, version 3: particle snapshots.
-- The parameter snapshot_s (piston displacements of the snapshots, "" for
-- none; not part of the job hash, so existing jobs keep their hashes) and
-- the path of the job's snapshot file, set by the worker when it starts
-- (or resumes) a job whose snapshot_s is not empty.

ALTER TABLE jobs ADD COLUMN snapshot_s TEXT NOT NULL DEFAULT '';
ALTER TABLE jobs ADD COLUMN snapshots TEXT;  -- path of the job's snapshot file (H5MD)

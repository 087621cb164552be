-- grainpress database schema, version 6: the walls' own sliding friction.
-- mu_t_wall (grain-plate) and mu_t_piston (grain-piston and grain-far wall)
-- are NULL when the job does not set them: the walls then have the grains'
-- mu_t, and the job's hash is the one it had before these columns existed
-- (the canonical form names a parameter of this kind only when it is set).

ALTER TABLE jobs ADD COLUMN mu_t_wall REAL;
ALTER TABLE jobs ADD COLUMN mu_t_piston REAL;

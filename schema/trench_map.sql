-- UrbanTrench trench map, layout 1.3.
-- A GeoPackage 1.3 file. The GeoPackage core tables (gpkg_spatial_ref_sys,
-- gpkg_contents, gpkg_geometry_columns) and the R-tree index on ut_arcs.geom are
-- created by the writer in the standard way; this file is the single source of the
-- project's own tables, read by utrench-extract to create them and by the SDK to
-- check them (every column named here must exist in a map the SDK opens).

-- One row per road arc: a road line between two intersections (or profile changes).
-- Left/right are relative to the arc's digitised direction (first vertex to last).
CREATE TABLE ut_arcs (
  fid               INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL,
  geom              LINESTRING NOT NULL,        -- EPSG:4326, lon/lat, GeoPackage binary
  arc_id            INTEGER NOT NULL UNIQUE,    -- stable id, also the SDK's ut_match.arc_id
  source_id         INTEGER NOT NULL DEFAULT 0, -- source feature id (OSM way id), 0 if unknown
  name              TEXT,                       -- street name, NULL if none
  road_class        TEXT,                       -- e.g. OSM highway value
  length_m          REAL NOT NULL CHECK (length_m > 0),
  w_left_m          REAL NOT NULL CHECK (w_left_m > 0),
  w_right_m         REAL NOT NULL CHECK (w_right_m > 0),
  h_left_m          REAL NOT NULL CHECK (h_left_m >= 0),
  h_right_m         REAL NOT NULL CHECK (h_right_m >= 0),
  coverage_left     REAL NOT NULL CHECK (coverage_left BETWEEN 0 AND 1),  -- share of stations with a facade
  coverage_right    REAL NOT NULL CHECK (coverage_right BETWEEN 0 AND 1),
  w_left_spread_m   REAL NOT NULL CHECK (w_left_spread_m >= 0),  -- robust spread (scaled MAD) along the arc
  w_right_spread_m  REAL NOT NULL CHECK (w_right_spread_m >= 0),
  h_left_spread_m   REAL NOT NULL CHECK (h_left_spread_m >= 0),
  h_right_spread_m  REAL NOT NULL CHECK (h_right_spread_m >= 0),
  stations          INTEGER NOT NULL CHECK (stations >= 1),     -- casting stations along the arc
  stations_left     INTEGER NOT NULL CHECK (stations_left >= 0),   -- stations that hit a left facade
  stations_right    INTEGER NOT NULL CHECK (stations_right >= 0),
  h_left_source     TEXT NOT NULL CHECK (h_left_source IN ('measured','levels','parts','default','none','citygml','cityjson','raster')),
  h_right_source    TEXT NOT NULL CHECK (h_right_source IN ('measured','levels','parts','default','none','citygml','cityjson','raster')),
  -- Added within layout 1.0 (optional for readers): stations that lie inside a footprint
  -- (a passage or a building over the road) and were not cast. coverage_* and the
  -- medians use the other stations - stations_inside.
  stations_inside   INTEGER NOT NULL DEFAULT 0 CHECK (stations_inside >= 0),
  ridge_left_m      REAL CHECK (ridge_left_m IS NULL OR ridge_left_m >= 0),
  ridge_right_m     REAL CHECK (ridge_right_m IS NULL OR ridge_right_m >= 0)
  -- ridge_left_m and ridge_right_m: added in layout 1.3, optional for readers (absent in a
  -- map of 1.2 and before; a 1.2 reader ignores them, extra columns; this comment stands after
  -- them so that SQLite's ALTER TABLE ... DROP COLUMN can still edit the table's text): the
  -- ridge, a second figure beside h_left_m / h_right_m where a roof rises behind the wall. The
  -- median, over the side's stations whose cast hit a wall of a 3D city model, of the highest
  -- roof point over that wall or behind it, metres above the building's ground; NULL where no
  -- station hit such a wall (2D footprints, open sides).
);

-- Key/value metadata about the map and how it was made.
-- Required keys: layout_version_major, layout_version_minor, software_version,
-- created_utc, metric_crs, and extraction parameters as param.<name>.
CREATE TABLE ut_metadata (
  key   TEXT PRIMARY KEY NOT NULL,
  value TEXT NOT NULL
);

-- The input files the map was made from.
CREATE TABLE ut_inputs (
  path       TEXT NOT NULL,
  role       TEXT NOT NULL,      -- 'osm', 'roads', 'buildings', 'heights' (a height raster, 1.1)
  size_bytes INTEGER NOT NULL,
  sha256     TEXT NOT NULL
);

-- Added in layout 1.2, optional for readers (a map without it has no openings and is read
-- as before; a 1.1 reader ignores it). Where one side of an arc opens onto another street
-- at one of the arc's end nodes: the stretch of that side's facade line (the line parallel
-- to the arc at w_left_m / w_right_m) that the cross street's corridor crosses, found from
-- the road graph and the cross arc's own facade distances (extract/README.md).
-- Along-track positions are metres from the arc's first vertex along the arc, extended
-- straight past its ends: an opening at the last node reaches past length_m, one at the
-- first node starts below 0.
CREATE TABLE ut_openings (
  fid            INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL,
  arc_id         INTEGER NOT NULL,                                -- ut_arcs.arc_id
  side           TEXT NOT NULL CHECK (side IN ('left','right')),  -- relative to the digitised direction
  start_m        REAL NOT NULL,
  end_m          REAL NOT NULL CHECK (end_m > start_m),
  width_m        REAL NOT NULL CHECK (width_m > 0),               -- end_m - start_m, along the arc
  node           TEXT NOT NULL CHECK (node IN ('first','last')),  -- the end node the cross street meets
  cross_arc_id   INTEGER NOT NULL                                 -- the cross street's arc (ut_arcs.arc_id)
);
CREATE INDEX ut_openings_arc_id ON ut_openings (arc_id);

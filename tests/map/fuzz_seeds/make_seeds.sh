#!/bin/sh
# Remakes the map reader's fuzz seeds from a real map: utrench-extract's map of the Helsinki
# extract, cut down to a few arcs and packed into 512-byte pages so that a whole file fits
# the fuzzer's -max_len, and the geometry blobs of a few of its arcs.
#   tests/map/fuzz_seeds/make_seeds.sh BUILD_DIR [UT_DATA_DIR]
set -eu
build=$1
data=${2:-${UT_DATA_DIR:-../shared/data}}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/extract/utrench-extract" --osm "$data/osm/helsinki-center-2019.osm.pbf" -o "$work/hel.gpkg" >/dev/null
python3 - "$work/hel.gpkg" "$here" <<'PY'
import os, shutil, sqlite3, sys
src, here = sys.argv[1], sys.argv[2]
work = os.path.dirname(src)
def cut(name, keep):
    path = os.path.join(work, name)
    shutil.copyfile(src, path)
    db = sqlite3.connect(path)
    # The R-tree and its triggers are the writer's; the SDK reads only the tables.
    for (trigger,) in db.execute("SELECT name FROM sqlite_master WHERE type = 'trigger'").fetchall():
        db.execute('DROP TRIGGER "%s"' % trigger)
    for (table,) in db.execute("SELECT name FROM sqlite_master WHERE type = 'table' AND name LIKE 'rtree_%' AND sql LIKE '%VIRTUAL%'").fetchall():
        db.execute('DROP TABLE "%s"' % table)
    db.execute("DELETE FROM ut_arcs WHERE fid NOT IN (SELECT fid FROM ut_arcs ORDER BY arc_id LIMIT ?)", (keep,))
    db.execute("DELETE FROM ut_inputs")
    db.commit()
    db.execute("PRAGMA page_size = 512")
    db.execute("VACUUM")
    db.close()
    shutil.copyfile(path, os.path.join(here, "file", name))
cut("hel-1-arc.gpkg", 1)
cut("hel-4-arcs.gpkg", 4)
db = sqlite3.connect(src)
rows = db.execute("SELECT arc_id, geom FROM ut_arcs ORDER BY length(geom) LIMIT 2").fetchall()
rows += db.execute("SELECT arc_id, geom FROM ut_arcs ORDER BY length(geom) DESC LIMIT 1").fetchall()
for arc_id, blob in rows:
    open(os.path.join(here, "blob", "hel-arc-%d.gpb" % arc_id), "wb").write(blob)
PY
ls -l "$here/file" "$here/blob"

# mk/python.mk - db_tools' jobs: the default database, the demo, the
# benchmarks against other libraries.

DB := build/hand.hpdb
# what the database's bytes depend on: the renderer, poses, builder and
# format, and the library's feature stages (not its search or pose code)
DB_SRC := $(addprefix db_tools/,hand_model.py mesh_hand.py meshes/makehuman-hand/hand.npz render.py poses.py build.py \
    hpdb.py libhandpose.py) \
  $(addprefix $(BUILD)/obj/lib/,frame.o binarize.o otsu.o mask.o label.o downscale.o contour.o hlac.o \
    hilditch_table.o thin.o params.o features.o)

.PHONY: db db-robots demo bench

# make db PROFILE=op.ini: the operator's personal database instead,
# build/hand-op.hpdb, rendered through the profile's camera at its mount
# correction (docs/calibration.md); the default database is not touched.
ifeq ($(PROFILE),)
db: $(DB)
else
PERSONAL_DB := build/hand-$(basename $(notdir $(PROFILE))).hpdb
db: $(PERSONAL_DB)
$(PERSONAL_DB): $(PROFILE) $(DB_SRC) db_tools/camera.py | $(VENV)/.demo-installed $(BUILD)/libhandpose.so
	@echo "db: building the personal database of $(PROFILE) ($@: 20,448 entries; about 2.5 minutes on 2 cores)"
	HP_BUILD=$(BUILD) $(PY) -m db_tools build --profile $(PROFILE) --out $@
endif

$(DB): $(DB_SRC) | $(VENV)/.demo-installed $(BUILD)/libhandpose.so
	@echo "db: building the default database ($@: 20,448 entries, 12 capsule and 12 skinned-mesh hands x 3 mounts;" \
	  "about 2.5 minutes on 2 cores)"
	HP_BUILD=$(BUILD) $(PY) -m db_tools build --out $@

# The default database with the vendored robot hands' sections (Allegro,
# LEAP, Shadow: docs/retargeting.md), every entry retargeted once; needs the
# retarget extra (build/venv-extras). About 4 minutes on 2 cores.
ROBOTS_DB := build/hand-robots.hpdb
ROBOT_CONFIGS := $(addprefix db_tools/robots/,allegro_hand_right.yml leap_hand_right.yml shadow_hand_right.yml \
  allegro_hand_left.yml leap_hand_left.yml shadow_hand_left.yml)
db-robots: $(ROBOTS_DB)
$(ROBOTS_DB): $(DB) $(ROBOT_CONFIGS) db_tools/retarget.py db_tools/keypoints.py | $(EXTRAS_VENV)/.installed
	HP_BUILD=$(BUILD) $(EXTRAS_VENV)/bin/python -m db_tools retarget $(addprefix --robot ,$(ROBOT_CONFIGS)) \
	  --db $(DB) --out $@

# The main job: the held-out suite (six motions of hands not in the
# database) through hp_sim's default answer, the product's, said for a
# newcomer (db_tools demo): the table, a good, a median and a hard frame
# beside what the camera saw, one motion's plots over time. Its own time is
# measured and printed (the installs before it are not counted).
DEMO := build/demo
demo: deps-demo lib $(BUILD)/hp_sim
	@t0=$$(date +%s); $(MAKE) --no-print-directory db && t1=$$(date +%s) && \
	echo "demo: rendering six held-out motions (90 frames each: hands not in the database, every skin tone," && \
	echo "      textured backgrounds, the mount a few mm and degrees off) and running build/hp_sim on every frame" && \
	echo "      (its default: the product's answer, hp_pose_estimate)" && \
	HP_BUILD=$(BUILD) $(PY) -m db_tools demo --db $(DB) --suite build/accuracy --out $(DEMO) && \
	t2=$$(date +%s) && \
	echo "demo: its own work took $$((t2 - t0)) s on this machine ($$((t1 - t0)) s of it the database, when it" && \
	echo "      had to be built); the table is in $(DEMO)/accuracy.md. The paper's rule (the best entry alone)" && \
	echo "      for comparison: build/venv/bin/python -m db_tools accuracy --paper (docs/accuracy.md)"

bench: deps $(VENV)/.bench-installed all
	$(PY) bench/bench.py --hp-bench $(BUILD)/hp_bench --json $(BUILD)/bench.json
	$(PY) bench/bench_search.py --build $(BUILD) --json $(BUILD)/bench-search.json
	$(PY) bench/bench_product.py --build $(BUILD) --db $(BUILD)/hand.hpdb --json $(BUILD)/bench-product.json

$(VENV)/.bench-installed: bench/requirements.txt $(VENV)/.installed
	$(VENV)/bin/pip install -q --disable-pip-version-check -r bench/requirements.txt
	@touch $@

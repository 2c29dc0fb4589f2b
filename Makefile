# pictoon: `make demo` sets everything up and runs the demo; `make test` runs the whole suite.
# Both install what is missing (Debian packages, then a virtualenv in .venv/) and are quick
# when everything is already there.

SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

# Debian packages: PortAudio (microphone), EGL/Mesa (headless OpenGL), GLFW (windows), ffmpeg
# (audio/video), espeak-ng (speech for training and the demo), PulseAudio (a virtual microphone
# for tests), Xvfb and xdotool (the editor's GUI test), Chromium (the SVG browser check), git
# (the packaging test builds from the tracked files).
APT_PACKAGES := python3 python3-venv python3-pip ca-certificates ffmpeg espeak-ng libespeak-ng1 \
	pulseaudio pulseaudio-utils libportaudio2 libegl1 libegl-mesa0 libgl1-mesa-dri libgl1 \
	libglfw3 xvfb xauth xdotool chromium sox fonts-dejavu-core git

.PHONY: all setup system venv demo test bench lipmodel clean help

all: help

help:
	@echo "make demo   - install what is missing, then run 'pictoon demo' (writes demo-out/)"
	@echo "make test   - install what is missing, then run the whole test suite"
	@echo "make bench  - run the benchmarks in bench/"
	@echo "make lipmodel - rebuild the shipped lip model from ../shared/data/grid_s1 (minutes)"

setup: system venv

system:
	@missing=$$(for p in $(APT_PACKAGES); do \
		dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q '^install ok installed' || echo $$p; \
	done); \
	if [ -n "$$missing" ]; then \
		echo "Installing Debian packages:" $$missing; \
		export DEBIAN_FRONTEND=noninteractive; \
		apt-get update -qq && apt-get install -y -qq --no-install-recommends $$missing; \
	fi

venv: $(STAMP)

$(STAMP): pyproject.toml | system
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip setuptools wheel
	$(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

demo: setup
	$(VENV)/bin/pictoon demo

test: setup
	$(PY) -m pytest -q

lipmodel: setup
	$(PY) tools/build_lipmodel.py

bench: setup
	@for b in bench/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

clean:
	rm -rf $(VENV) demo-out build *.egg-info

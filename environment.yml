# For conda and Binder. Python is pinned; everything else comes from the same pinned lock that
# `make install` uses, so the stored notebook outputs hold here too (defusedxml, which reads the
# untrusted URDF files, among them).
#   conda env create -f environment.yml && conda activate course-kin && jupyter lab
name: course-kin
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r requirements.lock
      - -e .

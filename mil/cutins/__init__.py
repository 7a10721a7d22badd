"""Aggressive cut-ins: detection in highD recordings (:mod:`.detect`), the per-frame
feature table (:mod:`.features`), one scenario per event (:mod:`.scenarios`), matching
against a ground truth (:mod:`.match`) and the whole `mil extract` (:mod:`.extract`)."""

# Tune the paper's own law: sign switching, every other default kept.
# Shows how much the gains alone change, with the switching function fixed.
switching: sign

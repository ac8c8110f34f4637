"""hipexo.stats"""

"""hipexo.runtime"""

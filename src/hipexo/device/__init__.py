"""hipexo.device"""

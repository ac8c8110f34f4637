"""hipexo.analysis"""

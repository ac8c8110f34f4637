"""hipexo.study"""

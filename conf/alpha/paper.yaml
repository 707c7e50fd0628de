# The weight alpha of the attention-point loss g_f (paper Eq. 1). The paper does not give
# its value; 1.0 weights g_f like the image and joint errors.
value: 1.0

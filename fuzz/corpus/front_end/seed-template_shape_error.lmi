// A shape error inside a template is reported at the template, with the use site.
def grow(X) = X + eye(3);
var P: sym(2);
lmi c: grow(P) > 0;
//~ E0300 @2:15 shape mismatch in `+`: left is 2x2, right is 3x3

"""Writing the syntax (informative): the bit writer, the writer of the syntax tables of
clause 6 and the unit framer, which the encoder and the conformance-package generator
use. The normative layer (``mbmc.syntax``, ``mbmc.decoder``, ``mbmc.entropy``) only
reads; nothing here is part of the decoding process."""

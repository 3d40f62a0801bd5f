"""Annex B.5 The name words: the pieces a `name` (4.10.5) is spelled with.

A joint, DOF or group name is coded as a list of pieces, each a 7-bit index into
NAME_WORDS or (index LITERAL_PIECE) a literal string. The words are the vocabulary of
the public BVH and rig naming conventions (CMU and daz/Poser, Mixamo, MotionBuilder
HumanIK, 3ds Max Biped, Bandai-Namco) and the anatomical abbreviations of hand
tracking (CMC, MCP, PIP, DIP, IP; FE flexion-extension, AA abduction-adduction), in
the spellings those conventions use (Capitalised, lower case, and upper case where a
convention writes them so), with separators and digits. The order is the table's
only: every index costs 7 bits.
"""

from __future__ import annotations

NAME_WORDS: tuple[str, ...] = (
    # separators and digits (0 .. 14)
    "_", ".", ":", "-", " ", "0", "1", "2", "3", "4", "5", "6", "7", "8", "9",
    # side letters (15 .. 18)
    "L", "R", "l", "r",
    # body, capitalised (19 .. 78)
    "Root", "Hips", "Hip", "Pelvis", "Spine", "Chest", "Abdomen", "Waist", "Torso", "Body",
    "Neck", "Head", "Jaw", "Eye", "Shoulder", "Collar", "Clavicle", "Shldr", "Arm", "Fore",
    "ForeArm", "Elbow", "Wrist", "Hand", "Palm", "Leg", "Up", "Upper", "Low", "Lower",
    "Thigh", "Shin", "Calf", "Knee", "Ankle", "Foot", "Heel", "Toe", "Toes", "Base",
    "Buttock", "Joint", "End", "Site", "Nub", "Tip", "Left", "Right", "Thumb", "Index",
    "Middle", "Mid", "Ring", "Pinky", "Little", "Finger", "Metacarpal", "Proximal",
    "Distal", "Bip",
    # body, lower case (79 .. 111)
    "body", "torso", "root", "hips", "hip", "pelvis", "spine", "chest", "abdomen", "neck", "head", "eye",
    "shoulder", "collar", "arm", "hand", "leg", "thigh", "shin", "knee", "foot", "toe",
    "left", "right", "thumb", "index", "middle", "ring", "pinky", "finger", "joint", "end",
    "mixamorig",
    # hand anatomy, upper case (112 .. 126)
    "WRIST", "THUMB", "INDEX", "MIDDLE", "RING", "PINKY", "LITTLE", "CMC", "MCP", "PIP",
    "DIP", "IP", "FE", "AA", "TIP",
)

#: The piece index that is followed by a literal string instead of naming a word.
LITERAL_PIECE = len(NAME_WORDS)

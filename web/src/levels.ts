// Profiles and levels (Annex A) and the sample range (7.2).

export const MODE_POSTURE = 0;
export const MODE_GESTURE = 1;
export const MODE_HYBRID = 2;
export const MODE_TRANSFORM = 3;
export const MODE_NAMES: Record<number, string> = { 0: "posture", 1: "gesture", 2: "hybrid", 3: "transform" };

// A.1 Profiles: the group modes a stream of each profile may use.
export const PROFILES: Record<number, { name: string; modes: readonly number[] }> = {
  0: { name: "Posture", modes: [MODE_POSTURE] },
  1: { name: "Model", modes: [MODE_POSTURE, MODE_GESTURE] },
  2: { name: "Full", modes: [MODE_POSTURE, MODE_GESTURE, MODE_HYBRID, MODE_TRANSFORM] },
};

// A.2 Independently of the level, a hybrid transform has at most 65 points.
export const MAX_TRANSFORM_SIZE = 65;

export interface Level {
  level: number;
  MaxDofs: number;
  MaxGroups: number;
  MaxPostureEntries: number;
  MaxGestureEntries: number;
  MaxGestureLength: number;
  MaxLagBits: number;
  MaxFrames: number;
  MaxUnitSize: number;
  MaxSegmentsPerUnit: number;
  MaxCoeffs: number;
  MaxBlendLength: number;
  MaxTableSamples: number;
  MaxJoints: number;
  MaxGroupSkew: number;
  MaxIndexPoints: number;
}

// A.2 Level limits
export const LEVELS: Record<number, Level> = {
  1: { level: 1, MaxDofs: 64, MaxGroups: 8, MaxPostureEntries: 256, MaxGestureEntries: 64,
       MaxGestureLength: 32, MaxLagBits: 6, MaxFrames: 2 ** 16, MaxUnitSize: 2 ** 16,
       MaxSegmentsPerUnit: 4096, MaxCoeffs: 4, MaxBlendLength: 16, MaxTableSamples: 2 ** 18,
       MaxJoints: 64, MaxGroupSkew: 2 ** 11, MaxIndexPoints: 2 ** 12 },
  2: { level: 2, MaxDofs: 192, MaxGroups: 16, MaxPostureEntries: 1024, MaxGestureEntries: 256,
       MaxGestureLength: 64, MaxLagBits: 8, MaxFrames: 2 ** 20, MaxUnitSize: 2 ** 20,
       MaxSegmentsPerUnit: 2 ** 16, MaxCoeffs: 8, MaxBlendLength: 32, MaxTableSamples: 2 ** 21,
       MaxJoints: 128, MaxGroupSkew: 2 ** 13, MaxIndexPoints: 2 ** 14 },
  3: { level: 3, MaxDofs: 512, MaxGroups: 32, MaxPostureEntries: 4096, MaxGestureEntries: 1024,
       MaxGestureLength: 64, MaxLagBits: 10, MaxFrames: 2 ** 24, MaxUnitSize: 2 ** 24,
       MaxSegmentsPerUnit: 2 ** 16, MaxCoeffs: 8, MaxBlendLength: 64, MaxTableSamples: 2 ** 23,
       MaxJoints: 256, MaxGroupSkew: 2 ** 15, MaxIndexPoints: 2 ** 16 },
};

// 7.2 Sample range: signed 24-bit
export const SAMPLE_MIN = -(2 ** 23);
export const SAMPLE_MAX = 2 ** 23 - 1;
